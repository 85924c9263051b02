#version 460
// Writes the eye-space unit normal, turned to the side of the triangle the camera sees: scenes
// may have inconsistent winding and nothing is culled, so the side seen is the side shaded. The
// side is the triangle's (its plane from the position's derivatives), not the interpolated
// normal's: a smooth normal may lean away from the camera on a triangle that faces it, and
// negating it there would point it into the surface.
layout(location = 0) in vec3 eye_normal;
layout(location = 1) in vec3 eye_position;
layout(location = 0) out vec4 normal_out;

void main() {
    vec3 n = normalize(eye_normal);
    vec3 face = cross(dFdx(eye_position), dFdy(eye_position));
    // The face's normal towards the camera (the eye is at the origin).
    face = dot(face, eye_position) > 0.0 ? -face : face;
    normal_out = vec4(dot(n, face) < 0.0 ? -n : n, 1.0);
}
