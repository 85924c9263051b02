//! Encodings shared by the passes (`glsl/common.glsl`): normals, f16 storage.

use glam::{Vec2, Vec3};

/// A zero or non-finite normal is taken to face the camera (`pos` is the eye position).
pub fn safe_normal(n: Vec3, pos: Vec3) -> Vec3 {
    let len2 = n.dot(n);
    if !(len2 > 1e-12) || len2.is_infinite() {
        return (-pos).normalize();
    }
    n * (1.0 / len2.sqrt())
}

fn sign_not_negative(v: f32) -> f32 {
    if v >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

fn pack_snorm16(v: f32) -> u32 {
    ((v.clamp(-1.0, 1.0) * 32767.0).round() as i16) as u16 as u32
}

fn unpack_snorm16(bits: u32) -> f32 {
    ((bits as u16 as i16) as f32 / 32767.0).clamp(-1.0, 1.0)
}

/// Octahedral encoding of a unit normal into two snorm16 values (`packSnorm2x16`).
pub fn encode_normal(n: Vec3) -> u32 {
    let n = n / (n.x.abs() + n.y.abs() + n.z.abs());
    let e = if n.z >= 0.0 {
        Vec2::new(n.x, n.y)
    } else {
        Vec2::new((1.0 - n.y.abs()) * sign_not_negative(n.x), (1.0 - n.x.abs()) * sign_not_negative(n.y))
    };
    pack_snorm16(e.x) | (pack_snorm16(e.y) << 16)
}

/// Inverse of [`encode_normal`].
pub fn decode_normal(bits: u32) -> Vec3 {
    let e = Vec2::new(unpack_snorm16(bits & 0xFFFF), unpack_snorm16(bits >> 16));
    let mut n = Vec3::new(e.x, e.y, 1.0 - e.x.abs() - e.y.abs());
    let t = (-n.z).max(0.0);
    n.x += if n.x >= 0.0 { -t } else { t };
    n.y += if n.y >= 0.0 { -t } else { t };
    n.normalize()
}

/// `v` rounded to the nearest f16 (ties to even): the `f16_round()` every shader applies
/// before a 16-bit float store (the store's own rounding is the driver's choice).
pub fn f16_round(v: f32) -> f32 {
    f16_to_f32(f32_to_f16(v))
}

/// The f16 nearest to `v` (ties to even), as bits.
pub fn f32_to_f16(v: f32) -> u16 {
    let bits = v.to_bits();
    let sign = ((bits >> 16) & 0x8000) as u16;
    let exp = ((bits >> 23) & 0xFF) as i32;
    let mant = bits & 0x7F_FFFF;
    if exp == 0xFF {
        return sign | 0x7C00 | if mant != 0 { 0x200 } else { 0 };
    }
    let e = exp - 127 + 15;
    if e >= 0x1F {
        return sign | 0x7C00;
    }
    if e <= 0 {
        if e < -10 {
            return sign;
        }
        // Subnormal f16: shift the mantissa (with its implicit 1) and round to nearest even.
        let m = mant | 0x80_0000;
        let shift = (14 - e) as u32;
        let half = 1u32 << (shift - 1);
        let rest = m & ((1 << shift) - 1);
        let mut r = m >> shift;
        if rest > half || (rest == half && r & 1 == 1) {
            r += 1;
        }
        return sign | r as u16;
    }
    let mut r = ((e as u32) << 10) | (mant >> 13);
    let rest = mant & 0x1FFF;
    if rest > 0x1000 || (rest == 0x1000 && r & 1 == 1) {
        r += 1; // may carry into the exponent, which is still correct (up to infinity)
    }
    sign | r as u16
}

/// The value of f16 bits.
pub fn f16_to_f32(h: u16) -> f32 {
    let sign = ((h & 0x8000) as u32) << 16;
    let exp = ((h >> 10) & 0x1F) as u32;
    let mant = (h & 0x3FF) as u32;
    let bits = match exp {
        0 if mant == 0 => sign,
        0 => {
            // Subnormal: value = mant * 2^-24.
            return f32::from_bits(sign) + (mant as f32) * (1.0 / 16_777_216.0) * if sign != 0 { -1.0 } else { 1.0 };
        }
        0x1F => sign | 0x7F80_0000 | (mant << 13),
        _ => sign | ((exp + 127 - 15) << 23) | (mant << 13),
    };
    f32::from_bits(bits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f16_rounding_matches_known_values() {
        assert_eq!(f16_round(1.0), 1.0);
        assert_eq!(f16_round(0.1), 0.099975586);
        assert_eq!(f16_round(65504.0), 65504.0);
        assert_eq!(f16_round(1e6), f32::INFINITY);
        assert_eq!(f16_round(-2.5), -2.5);
        assert_eq!(f16_round(1.0 + 1.0 / 4096.0), 1.0); // tie to even
        assert_eq!(f16_round(1e-6), 17.0 / 16_777_216.0); // subnormal: 17 x 2^-24
    }

    #[test]
    fn normals_survive_the_octahedral_round_trip() {
        for i in 0..500 {
            let a = i as f32 * 0.7;
            let b = i as f32 * 0.31;
            let n = Vec3::new(a.cos() * b.sin(), a.sin() * b.sin(), b.cos()).normalize();
            let back = decode_normal(encode_normal(n));
            assert!(back.dot(n) > 0.99999, "{n:?} -> {back:?}");
        }
    }
}
