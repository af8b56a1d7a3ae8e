#!/usr/bin/env bash
# Create (idempotently) the three venvs holding the peers our benchmarks compare against:
#   benchmarks/.venv-wisardpkg  wisardpkg 1.6.3 (C++/pybind11, compiled at install)
#   benchmarks/.venv-irsim      ir-sim 2.12.x
#   benchmarks/.venv-irsimx     irsim-x 1.1.4 (also installs a package named `irsim`)
# A venv that already works (right version imports; for ir-sim and irsim-x also
# benchmarks/peers/irsim_task.py --check passes) is skipped. See docs/peers.md. Usage:
#   bash benchmarks/peers.sh            # all three
#   bash benchmarks/peers.sh irsim      # only some: wisardpkg irsim irsimx
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
PY="${PYTHON:-python3}"
WISARDPKG_VERSION="1.6.3"
IRSIM_SPEC="ir-sim==2.12.*"
IRSIMX_SPEC="irsim-x==1.1.4"

log() { printf '[peers] %s\n' "$*"; }

# venv_ok DIR CHECK_PY : true if DIR/bin/python exists and runs CHECK_PY
venv_ok() {
  [[ -x "$1/bin/python" ]] && "$1/bin/python" -c "$2" >/dev/null 2>&1
}

make_venv() {
  local dir="$1"
  if [[ ! -x "$dir/bin/python" ]]; then
    log "creating venv $dir with $("$PY" --version 2>&1)"
    "$PY" -m venv "$dir"
  else
    log "reusing existing venv $dir"
  fi
  log "$dir: upgrading pip"
  "$dir/bin/python" -m pip install --quiet --upgrade pip
}

setup_wisardpkg() {
  local dir="$HERE/.venv-wisardpkg"
  local check="import wisardpkg, sklearn, numpy; assert wisardpkg.__version__ == '$WISARDPKG_VERSION', wisardpkg.__version__"
  if venv_ok "$dir" "$check"; then log "wisardpkg: $dir already works, skipping"; return; fi
  make_venv "$dir"
  log "wisardpkg: pip install pybind11 setuptools wheel numpy scikit-learn"
  "$dir/bin/python" -m pip install pybind11 setuptools wheel numpy scikit-learn
  log "wisardpkg: pip install --no-build-isolation wisardpkg==$WISARDPKG_VERSION (compiles C++, takes a few minutes)"
  "$dir/bin/python" -m pip install --no-build-isolation "wisardpkg==$WISARDPKG_VERSION"
  "$dir/bin/python" -c "$check"
  log "wisardpkg: ok"
}

setup_irsim() {
  local dir="$HERE/.venv-irsim"
  local check="import importlib.metadata as m, irsim; v=m.version('ir-sim'); assert v.startswith('2.12.'), v"
  if venv_ok "$dir" "$check" && task_check "$dir"; then log "ir-sim: $dir already works, skipping"; return; fi
  make_venv "$dir"
  log "ir-sim: pip install '$IRSIM_SPEC'"
  "$dir/bin/python" -m pip install "$IRSIM_SPEC"
  "$dir/bin/python" -c "$check"
  task_check "$dir" || { log "ir-sim: peers/irsim_task.py --check failed"; exit 1; }
  log "ir-sim: ok ($("$dir/bin/python" -c "import importlib.metadata as m; print(m.version('ir-sim'))"))"
}

# irsim_task.py --check: one headless env steps on its circle; for irsim-x also
# batches of 16/17/64 robots must all end in the same, right pose.
task_check() {
  "$1/bin/python" "$HERE/peers/irsim_task.py" --check >/dev/null 2>&1
}

setup_irsimx() {
  local dir="$HERE/.venv-irsimx"
  local check="import importlib.metadata as m, irsim; v=m.version('irsim-x'); assert v == '1.1.4', v"
  if venv_ok "$dir" "$check" && task_check "$dir"; then log "irsim-x: $dir already works, skipping"; return; fi
  make_venv "$dir"
  # irsim-x ships only an sdist and compiles its C++ core with -march=native.
  # On an AVX-512 host that defines __AVX512F__, so SIMD_WIDTH = 16, while its
  # batch kernels are 256-bit (8 lanes): the batch kinematics and lidar then
  # step 16 robots and compute 8, leaving half the robots unmoved and unscanned.
  # Build with AVX-512 off (SIMD_WIDTH = 8, matching the kernels) unless
  # IRSIMX_KEEP_AVX512=1. --no-cache-dir: never reuse a wheel built elsewhere.
  local flags=""
  if grep -qw avx512f /proc/cpuinfo 2>/dev/null && [[ "${IRSIMX_KEEP_AVX512:-0}" != 1 ]]; then
    flags="-mno-avx512f"
    log "irsim-x: AVX-512 host: building its C++ core with CFLAGS/CXXFLAGS=$flags"
  fi
  log "irsim-x: pip install --no-cache-dir --no-binary irsim-x --force-reinstall '$IRSIMX_SPEC'"
  CFLAGS="${CFLAGS:-} $flags" CXXFLAGS="${CXXFLAGS:-} $flags" \
    "$dir/bin/python" -m pip install --no-cache-dir --no-binary irsim-x --force-reinstall "$IRSIMX_SPEC"
  "$dir/bin/python" -c "$check"
  if ! task_check "$dir"; then
    "$dir/bin/python" "$HERE/peers/irsim_task.py" --check || true
    log "irsim-x: peers/irsim_task.py --check failed (see above)"; exit 1
  fi
  log "irsim-x: ok"
}

targets=("$@")
[[ ${#targets[@]} -eq 0 ]] && targets=(wisardpkg irsim irsimx)
for t in "${targets[@]}"; do
  case "$t" in
    wisardpkg) setup_wisardpkg ;;
    irsim) setup_irsim ;;
    irsimx) setup_irsimx ;;
    *) echo "unknown peer: $t (want wisardpkg, irsim, irsimx)" >&2; exit 2 ;;
  esac
done
log "done: ${targets[*]}"
