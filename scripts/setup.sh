#!/usr/bin/env bash
# One-time, idempotent set-up of a Debian 12 machine for building and testing mssao.
#
# 1. Debian packages: lavapipe (Mesa's CPU Vulkan driver), the Khronos validation layer,
#    the Vulkan loader and the static shaderc/glslang/SPIRV-Tools libraries; for the viewer
#    (examples/viewer, tests/viewer.rs) a virtual X server and the X client libraries winit's
#    X11 backend opens at run time.
# 2. A complete static shaderc archive where the `shaderc` crate looks by default. Debian's
#    libshaderc_combined.a lacks glslang (and its libshaderc.so cannot be linked alone), so the
#    crate's link fails, and without a library it compiles shaderc from source (about 11 minutes
#    on 2 cores). We merge Debian's static shaderc, glslang and SPIRV-Tools into one archive with
#    `ar -M` and install it in place of Debian's, which dpkg-divert moves aside (so package
#    upgrades land there and a re-run merges again). Any crate on this machine that depends on
#    mssao (or on shaderc) then builds with no environment variable or cargo config.
#
# Run as root (or with sudo available). Safe to run again: it only does what is missing.
set -euo pipefail


packages=(
  mesa-vulkan-drivers vulkan-validationlayers libvulkan1 libvulkan-dev vulkan-tools
  libshaderc-dev glslang-dev glslang-tools spirv-tools fonts-dejavu-core
  xvfb xauth libx11-6 libx11-xcb1 libxcb1 libxcursor1 libxi6 libxkbcommon0 libxkbcommon-x11-0
)

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

libdir=/usr/lib/x86_64-linux-gnu
combined="$libdir/libshaderc_combined.a"
debian="$libdir/libshaderc_combined.debian.a"
if [ "$(dpkg-divert --truename "$combined")" != "$debian" ]; then
  echo "setup: moving Debian's incomplete $combined aside to $debian (dpkg-divert)"
  "${sudo_cmd[@]}" dpkg-divert --local --rename --divert "$debian" --add "$combined" >/dev/null
fi
if [ ! -f "$combined" ] || [ "$combined" -ot "$debian" ]; then
  echo "setup: merging Debian's static shaderc/glslang/SPIRV-Tools into $combined"
  tmp="$(mktemp -d)"
  libs=("$debian")
  for l in glslang MachineIndependent GenericCodeGen OSDependent OGLCompiler HLSL \
           glslang-default-resource-limits SPIRV SPIRV-Tools-opt SPIRV-Tools; do
    libs+=("$libdir/lib$l.a")
  done
  script="CREATE $tmp/libshaderc_combined.a"$'\n'
  for a in "${libs[@]}"; do
    [ -f "$a" ] || { echo "setup: $a is missing" >&2; exit 1; }
    script+="ADDLIB $a"$'\n'
  done
  script+="SAVE"$'\n'"END"$'\n'
  ar -M <<<"$script"
  ranlib "$tmp/libshaderc_combined.a"
  "${sudo_cmd[@]}" install -m 644 "$tmp/libshaderc_combined.a" "$combined"
  rm -rf "$tmp"
fi

# The validation layer must be present: tests fail rather than skip without it.
if ! ls /usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json >/dev/null 2>&1; then
  echo "setup: VK_LAYER_KHRONOS_validation is not installed" >&2
  exit 1
fi
echo "setup: ok"
