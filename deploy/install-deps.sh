#!/usr/bin/env bash
# Installs every build, test and runtime dependency of locomem from Debian 12
# packages (apt only). Used by the README Quickstart, .ci/run and the Dockerfile.
#   deploy/install-deps.sh            build + test dependencies (default)
#   deploy/install-deps.sh --runtime  only the shared libraries the binaries need
#   deploy/install-deps.sh --list-runtime | --list-build
#                                     print the package names, one per line, and
#                                     install nothing (used by the Debian package's
#                                     Depends and by tests/deploy)
set -euo pipefail

mode=${1:-build}
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive

runtime_pkgs=(
  libgrpc++1.51 libprotobuf32 libopencv-core406 libopencv-imgproc406
  libopencv-imgcodecs406 libopencv-video406 libopencv-objdetect406 libcurl4 libspdlog1.10
  libsqlite3-0 libpq5 libyaml-cpp0.7 libcpp-httplib0.11 libprometheus-cpp-core1.0
  libprometheus-cpp-pull1.0 libssl3 ca-certificates openssl adduser
  wordnet wordnet-base
  libpocketsphinx3 libsphinxbase3 pocketsphinx-en-us libopusfile0 libwebrtc-audio-processing1
  libjpeg62-turbo
)
build_pkgs=(
  build-essential cmake ninja-build pkg-config git
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto
  libopencv-dev libeigen3-dev libcurl4-openssl-dev nlohmann-json3-dev
  libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
  libsqlite3-dev libpq-dev libhnswlib-dev libcpp-httplib-dev libyaml-cpp-dev
  libcli11-dev prometheus-cpp-dev libssl-dev zlib1g-dev wordnet-dev wordnet-base
  python3 python3-grpcio python3-grpc-tools python3-numpy python3-sklearn python3-yaml
  openssl curl sqlite3 file
  libpocketsphinx-dev libsphinxbase-dev pocketsphinx-en-us libopusfile-dev libopus-dev libogg-dev
  libwebrtc-audio-processing-dev libjpeg62-turbo-dev
  flite sox sctk
  postgresql postgresql-15
  haproxy
  chromium
)

case "$mode" in
  --runtime) pkgs=("${runtime_pkgs[@]}") ;;
  build|--build) pkgs=("${build_pkgs[@]}") ;;
  --list-runtime) printf '%s\n' "${runtime_pkgs[@]}"; exit 0 ;;
  --list-build) printf '%s\n' "${build_pkgs[@]}"; exit 0 ;;
  *) echo "usage: $0 [--runtime|--build|--list-runtime|--list-build]" >&2; exit 2 ;;
esac

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
