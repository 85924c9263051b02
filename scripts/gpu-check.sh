#!/usr/bin/env bash
# The GPU check: the bench and a 1024x1024 evaluation of the built-in atrium and the shared
# Sponzas on a machine with a real GPU, written as JSON under an output folder.
#
#   scripts/gpu-check.sh [OUT_DIR]          (default: $OUT, else out/gpu-check)
#
# Assumes only a Vulkan driver whose ICD file VK_DRIVER_FILES names (or one the loader finds
# on its own) and the release examples, built here beforehand when the GPU machine cannot
# build (`cargo build --release --examples`; carry target/release/examples). The scenes are
# read from shared/scenes or ../shared/scenes; those absent are skipped, and said so.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:-${OUT:-out/gpu-check}}"
mkdir -p "$out"

if [ -z "${VK_DRIVER_FILES:-}" ]; then
  for icd in /usr/share/vulkan/icd.d/nvidia_icd.json /etc/vulkan/icd.d/nvidia_icd.json \
             /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json; do
    if [ -f "$icd" ]; then export VK_DRIVER_FILES="$icd"; break; fi
  done
fi
echo "gpu-check: VK_DRIVER_FILES=${VK_DRIVER_FILES:-<loader default>}"

bin=target/release/examples
if [ ! -x "$bin/bench" ] || [ ! -x "$bin/evaluate" ]; then
  cargo build --release --example bench --example evaluate
fi
# The shared scenes where evaluate looks for them (../shared beside the checkout).
if [ ! -d ../shared/scenes ] && [ -d shared/scenes ]; then ln -s "$root/shared" ../shared; fi

# At most 8 files come back from a device run: three JSON reports, the evaluation's log and
# its three Pareto plots (beside the report, one per scene).
lscpu | grep -m1 "Model name" || true
for preset in low medium; do
  "$bin/bench" --sizes 1024x1024,1920x1080 --preset "$preset" --frames 20 --json "$out/bench-$preset.json"
done
# Ground truth is traced on the CPU (rayon: every core); a cache carried in out/ground-truth
# is reused.
"$bin/evaluate" --scenes all --size 1024 --frames 20 --path-frames 0 --json "$out/evaluate-1024.json" \
  > "$out/evaluate-1024.txt"
grep -E "^(device|scene|  [A-Z])" "$out/evaluate-1024.txt" || true
echo "gpu-check: wrote $out"
