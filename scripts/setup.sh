#!/usr/bin/env bash
# One-step setup on Debian bookworm: install every dependency, then configure and build in build/.
# Idempotent: packages already present are not reinstalled, and an up-to-date build is a no-op.
#   OAD2D_SKIP_BUILD=1   install only
#   OAD2D_BUILD_TYPE=... CMake build type (default Release)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

# Runtime/build dependencies, then test-only ones (python3-numpy/sklearn check our npy IO and
# classification report against the reference implementations; the library never needs Python).
packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libtorch-dev libopenblas0-pthread
  libopencv-dev libopencv-contrib-dev
  libeigen3-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libcpp-httplib-dev libssl-dev ca-certificates
  libmosquitto-dev libyaml-cpp-dev  # oad2d watch: MQTT alerts, YAML camera configs
  libgloo-dev  # c10d's Gloo process group headers: distributed training and eval-videos (docs/distributed.md)
  clang  # libFuzzer + sanitizers for the parser harnesses (scripts/fuzz.sh, docs/hardening.md)
  libgtest-dev libgmock-dev libbenchmark-dev zlib1g-dev
  opencv-doc
  python3 python3-numpy python3-sklearn python3-jsonschema
  mosquitto ffmpeg  # the watch tests start a real broker and stream a clip over UDP
  chromium          # the watch test screenshots the status page headless
  procps  # pgrep: the eval-videos test checks that no analyze child outlives a SIGTERM
)

# npm fetches the pretrained pose models. Debian's nodejs/npm only where no node is installed
# already (a node from elsewhere conflicts with Debian's npm package).
command -v npm >/dev/null 2>&1 || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Pretrained BlazePose models from the npm package @mediapipe/pose (Apache-2.0), pinned in
# models/mediapipe/package.json; installed next to it, never committed.
mp_dir=models/mediapipe
if [ ! -f "$mp_dir/node_modules/@mediapipe/pose/pose_landmark_full.tflite" ]; then
  echo "setup: fetching @mediapipe/pose with npm" >&2
  (cd "$mp_dir" && npm install --no-audit --no-fund --loglevel=error)
  # The package's WebAssembly runtime (12 MB) is for browsers; we run the .tflite files with our
  # own executor, so only the models are kept (models/ stays under DESIGN.md's 60 MB).
  rm -f "$mp_dir"/node_modules/@mediapipe/pose/pose_solution_*wasm_bin.wasm
fi

[ "${OAD2D_SKIP_BUILD:-0}" = 1 ] && exit 0

build_type="${OAD2D_BUILD_TYPE:-Release}"
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE="$build_type" \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache
fi
cmake --build build --parallel "$(nproc)"
