#!/usr/bin/env bash
# Create (idempotently) the three venvs holding the peers our benchmarks compare against:
#   benchmarks/.venv-wisardpkg  wisardpkg 1.6.3 (C++/pybind11, compiled at install)
#   benchmarks/.venv-irsim      ir-sim 2.12.x
#   benchmarks/.venv-irsimx     irsim-x 1.1.4 (also installs a package named `irsim`)
# A venv whose check import already works is skipped. Usage:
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
  if venv_ok "$dir" "$check"; then log "ir-sim: $dir already works, skipping"; return; fi
  make_venv "$dir"
  log "ir-sim: pip install '$IRSIM_SPEC'"
  "$dir/bin/python" -m pip install "$IRSIM_SPEC"
  "$dir/bin/python" -c "$check"
  log "ir-sim: ok ($("$dir/bin/python" -c "import importlib.metadata as m; print(m.version('ir-sim'))"))"
}

setup_irsimx() {
  local dir="$HERE/.venv-irsimx"
  local check="import importlib.metadata as m, irsim; v=m.version('irsim-x'); assert v == '1.1.4', v"
  if venv_ok "$dir" "$check"; then log "irsim-x: $dir already works, skipping"; return; fi
  make_venv "$dir"
  log "irsim-x: pip install '$IRSIMX_SPEC'"
  "$dir/bin/python" -m pip install "$IRSIMX_SPEC"
  "$dir/bin/python" -c "$check"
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
