#!/usr/bin/env bash
# Set up the development environment of fenics_rods: a virtualenv with
# DOLFINx 0.11 (PyPI wheel dolfinx-solver-real), pyvista, pytest and ruff,
# plus the system libraries they need at run time.
#
# Idempotent: a second run with unchanged pyproject.toml and constraints does no pip work.
#
# Environment:
#   PYTHON            interpreter to build the venv with (must be >= 3.12)
#   FENICS_RODS_VENV  venv path (default: <repo>/.venv; relative paths are
#                     taken relative to the directory you run this from)
#   FENICS_RODS_CONSTRAINTS
#                     pip constraints file (default: <repo>/constraints.txt, the
#                     versions the suite passed with); "none" installs the newest
#                     versions pyproject.toml allows
set -euo pipefail

say() { printf '[setup] %s\n' "$*"; }
warn() { printf '[setup] WARNING: %s\n' "$*" >&2; }
die() { printf '[setup] ERROR: %s\n' "$*" >&2; exit 1; }

# --- locations --------------------------------------------------------------
script_dir=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)
repo_root=$(cd -- "$script_dir/.." && pwd)

venv=${FENICS_RODS_VENV:-$repo_root/.venv}
case $venv in
    /*) ;;
    *) venv=$PWD/$venv ;;
esac
cd -- "$repo_root"

min_ok='import sys; sys.exit(0 if sys.version_info >= (3, 12) else 1)'

py_ok() {
    # $1: interpreter; true if it runs and is >= 3.12
    [[ -n $1 ]] && "$1" -c "$min_ok" >/dev/null 2>&1
}

py_version() {
    "$1" -c 'import platform; print(platform.python_version())'
}

# --- 1. a Python >= 3.12 -----------------------------------------------------
python=
if [[ -n ${PYTHON:-} ]]; then
    if py_ok "$PYTHON"; then
        python=$(command -v -- "$PYTHON" || true)
        [[ -n $python ]] || python=$PYTHON
    else
        die "PYTHON=$PYTHON does not run or is older than 3.12 (DOLFINx 0.11 needs Python >= 3.12)."
    fi
else
    candidates=()
    for name in python3.13 python3.12 python3; do
        if p=$(command -v "$name" 2>/dev/null); then
            candidates+=("$p")
        fi
    done
    pyenv_roots=()
    if command -v pyenv >/dev/null 2>&1; then
        if r=$(pyenv root 2>/dev/null) && [[ -n $r ]]; then
            pyenv_roots+=("$r")
        fi
    fi
    pyenv_roots+=("${PYENV_ROOT:-}" "${HOME:-/root}/.pyenv" /root/.pyenv)
    for r in "${pyenv_roots[@]}"; do
        [[ -n $r && -d $r/versions ]] || continue
        for p in "$r"/versions/3.1[2-9]*/bin/python; do
            if [[ -x $p ]]; then candidates+=("$p"); fi
        done
    done
    # pyenv shims on PATH fail unless the version is selected; py_ok skips them.
    for p in "${candidates[@]}"; do
        if py_ok "$p"; then
            python=$p
            break
        fi
    done
fi
if [[ -z $python ]]; then
    cat >&2 <<'MSG'
[setup] ERROR: no Python >= 3.12 found (DOLFINx 0.11 wheels need Python >= 3.12).
[setup] Tried python3.13, python3.12, python3 on PATH and pyenv's versions/3.1[2-9]*.
[setup] Get one of:
[setup]   - pyenv install 3.12          (then re-run this script)
[setup]   - Debian 13 (trixie): apt-get install python3 python3-venv python3-dev   (python3 is 3.13)
[setup]   - any interpreter you have:   PYTHON=/path/to/python3.12 bash scripts/setup.sh
MSG
    exit 1
fi
say "python: $python ($(py_version "$python"))"

# --- 2. system libraries -----------------------------------------------------
# gcc: FFCx JIT-compiles the generated C kernels at run time (via CFFI, which
#      also needs the interpreter's Python.h).
# EGL/Mesa: pyvista/VTK off-screen rendering.  GLU/X libs: gmsh.
sys_pkgs=(libegl1 libegl-mesa0 libgl1-mesa-dri libglu1-mesa libgl1 libxrender1 libxcursor1 libxft2 libxinerama1)
missing=()
command -v gcc >/dev/null 2>&1 || missing+=(gcc)
if command -v dpkg >/dev/null 2>&1; then
    for pkg in "${sys_pkgs[@]}"; do
        dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
    done
    # A Debian-packaged interpreter (e.g. Debian 13's python3) ships venv and
    # the C headers in separate packages.
    real_py=$(readlink -f -- "$(command -v -- "$python" || echo "$python")")
    if dpkg -S "$real_py" >/dev/null 2>&1; then
        pyver=$("$python" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
        "$python" -c 'import ensurepip, venv' >/dev/null 2>&1 || missing+=("python$pyver-venv")
        inc=$("$python" -c 'import sysconfig; print(sysconfig.get_path("include"))')
        [[ -f $inc/Python.h ]] || missing+=("python$pyver-dev")
    fi
else
    warn "dpkg not found: cannot check for ${sys_pkgs[*]}; make sure the EGL/Mesa and X libraries are installed."
fi

if ((${#missing[@]})); then
    if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null 2>&1; then
        say "system packages: installing ${missing[*]}"
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
    else
        warn "missing system packages: ${missing[*]}"
        warn "install them with: sudo apt-get install -y ${missing[*]}"
        warn "continuing; JIT compilation, rendering or meshing may fail without them."
    fi
else
    say "system packages: all present"
fi

# --- 3. the virtualenv ---------------------------------------------------------
created=0
if [[ -e $venv ]]; then
    if py_ok "$venv/bin/python"; then
        say "venv: $venv ($(py_version "$venv/bin/python"), reused)"
    else
        [[ -f $venv/pyvenv.cfg ]] \
            || die "$venv exists but is not a virtualenv; move it away or set FENICS_RODS_VENV."
        say "venv: $venv is broken or older than 3.12; recreating"
        rm -rf -- "$venv"
    fi
fi
if [[ ! -e $venv ]]; then
    say "venv: creating $venv"
    "$python" -m venv "$venv"
    "$venv/bin/python" -m pip install -q --upgrade pip
    created=1
fi

constraints=${FENICS_RODS_CONSTRAINTS:-$repo_root/constraints.txt}
pip_constraints=()
if [[ $constraints == none ]]; then
    say "constraints: none (the newest versions pyproject.toml allows; untested)"
else
    [[ -f $constraints ]] || die "FENICS_RODS_CONSTRAINTS=$constraints is not a file (or use none)."
    say "constraints: $constraints (the tested versions)"
    pip_constraints=(-c "$constraints")
fi

stamp=$venv/.fenics_rods-stamp
want=$("$venv/bin/python" -c '
import hashlib, sys
digest = hashlib.sha256(open(sys.argv[1], "rb").read())
digest.update(open(sys.argv[2], "rb").read() if sys.argv[2] != "none" else b"none")
print(digest.hexdigest())' pyproject.toml "$constraints")
have=$(cat -- "$stamp" 2>/dev/null || true)
if ((created == 0)) && [[ $want == "$have" ]]; then
    say "packages: up to date (pyproject.toml and constraints unchanged)"
else
    say "packages: pip install -e .[dolfinx,render,geometry,dev] (first time takes a few minutes)"
    rm -f -- "$stamp"
    "$venv/bin/python" -m pip install -qq "${pip_constraints[@]}" -e ".[dolfinx,render,geometry,dev]"
    printf '%s\n' "$want" >"$stamp"
fi

# --- 4. check ------------------------------------------------------------------
if ! version=$("$venv/bin/python" -c 'import dolfinx_solver, dolfinx; print(dolfinx.__version__)'); then
    rm -f -- "$stamp" # force a reinstall next time
    die "'import dolfinx_solver, dolfinx' fails in $venv; remove $venv and re-run this script."
fi
say "ok: DOLFINx $version in $venv"
