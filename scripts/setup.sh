#!/usr/bin/env bash
# Installs what smpc needs to build and run on Debian, each only when the very file or
# command the build uses is missing:
#   cmake, make, a C++ compiler  HiGHS is built from source by highs-sys (cmake + make + c++)
#   libclang-dev                 highs-sys runs bindgen, which loads libclang (libclang.so or
#                                libclang-N.so.1) and needs clang's own headers (stddef.h)
#   fonts-dejavu-core            the TrueType font of the PNG figures
#   python3, python3-venv        the Robotarium client runs in a Python venv
#   haproxy                      the load balancer in front of replicas (deploy/haproxy.cfg;
#                                the replica tests and smpc bench-replicas start it)
#   coinor-libcbc-dev            with --with-cbc only: CBC for the `cbc` cargo feature (the
#                                third backend of `smpc solvers`; the tests build it)
#   chromium                     with --with-chromium only: the headless browser the live
#                                page's test renders the page in (scripts/live_page.sh)
#   bash scripts/setup.sh [--with-cbc] [--with-chromium]
set -euo pipefail
cd "$(dirname "$0")/.."
with_cbc=false
with_chromium=false
for arg in "$@"; do
  case "$arg" in
    --with-cbc) with_cbc=true;;
    --with-chromium) with_chromium=true;;
    *) echo "setup: unknown argument $arg" >&2; exit 2;;
  esac
done

# The shared library bindgen (clang-sys) loads: libclang.so (libclang-dev) or libclang-N.so.1
# (libclang1-N); libclang-cpp.so.N is a different library and does not count.
has_libclang() {
  local f
  for f in /usr/lib/llvm-*/lib/libclang.so /usr/lib/llvm-*/lib/libclang-[0-9]*.so* \
    /usr/lib/*-linux-gnu/libclang.so /usr/lib/*-linux-gnu/libclang-[0-9]*.so*; do
    [ -e "$f" ] && return 0
  done
  return 1
}
# clang's resource headers, which bindgen's parse of the HiGHS C API needs.
has_clang_headers() {
  local f
  for f in /usr/lib/llvm-*/lib/clang/*/include/stddef.h; do
    [ -e "$f" ] && return 0
  done
  return 1
}

missing=()
command -v cmake >/dev/null 2>&1 || missing+=(cmake)
command -v make >/dev/null 2>&1 || missing+=(make)
command -v c++ >/dev/null 2>&1 || missing+=(g++)
if ! has_libclang || ! has_clang_headers; then missing+=(libclang-dev); fi
[ -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] || missing+=(fonts-dejavu-core)
command -v python3 >/dev/null 2>&1 || missing+=(python3)
python3 -c "import ensurepip, venv" >/dev/null 2>&1 || missing+=(python3-venv)
command -v haproxy >/dev/null 2>&1 || [ -x /usr/sbin/haproxy ] || missing+=(haproxy)
# the library coin_cbc links (libCbcSolver.so, the -dev package's link)
has_cbc() {
  local f
  for f in /usr/lib/*-linux-gnu/libCbcSolver.so /usr/lib/libCbcSolver.so; do
    [ -e "$f" ] && return 0
  done
  return 1
}
if $with_cbc && ! has_cbc; then missing+=(coinor-libcbc-dev); fi
if $with_chromium && ! command -v chromium >/dev/null 2>&1; then missing+=(chromium); fi

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
has_libclang || { echo "setup: libclang-dev was installed but no libclang.so is found" >&2; exit 1; }
has_clang_headers || { echo "setup: clang's headers (stddef.h) are still missing" >&2; exit 1; }
command -v cargo >/dev/null 2>&1 || { echo "setup: cargo is not installed (install Rust with rustup)" >&2; exit 1; }
command -v haproxy >/dev/null 2>&1 || [ -x /usr/sbin/haproxy ] || { echo "setup: haproxy was installed but is not found" >&2; exit 1; }
if $with_cbc && ! has_cbc; then echo "setup: coinor-libcbc-dev was installed but libCbcSolver.so is not found" >&2; exit 1; fi
if $with_chromium && ! command -v chromium >/dev/null 2>&1; then echo "setup: chromium was installed but is not found" >&2; exit 1; fi

if ! ls target/release/build/highs-sys-*/out/lib*/libhighs.a >/dev/null 2>&1; then
  echo "setup: the first build compiles HiGHS from source: about 5 to 7 minutes on 2 cores" >&2
fi
