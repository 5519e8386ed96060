#!/usr/bin/env bash
# Shake out tests whose pass depends on one machine's round-off: run the suite of a committed
# snapshot with OpenBLAS forced to other kernel families and with the JIT compiled under
# other flags (each flag set with its own JIT cache, so it really recompiles). A test that
# passes on one variant and fails on another is a bug: fix the test or the code.
#
#   bash scripts/shakeout.sh [COMMIT] [VARIANT ...]
#
# COMMIT defaults to HEAD; VARIANTs default to all of:
#   blas-Prescott blas-Haswell blas-Zen jit-native jit-O3-nofma
# Results: out/shakeout/<variant>.log (pytest's summary at the end of each).
set -euo pipefail
repo=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.." && pwd)
commit=${1:-HEAD}
shift || true
variants=("$@")
((${#variants[@]})) || variants=(blas-Prescott blas-Haswell blas-Zen jit-native jit-O3-nofma)
python=$repo/.venv/bin/python
[[ -x $python ]] || { echo "run make setup first" >&2; exit 1; }

snap=$(mktemp -d /tmp/fenics-rods-shakeout.XXXXXX)
git -C "$repo" worktree add --detach "$snap" "$commit" >/dev/null
trap 'git -C "$repo" worktree remove --force "$snap"' EXIT
mkdir -p "$repo/out/shakeout"

for variant in "${variants[@]}"; do
    env_args=(PYTHONPATH="$snap" OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1)
    case $variant in
        blas-*) env_args+=(OPENBLAS_CORETYPE="${variant#blas-}") ;;
        jit-*)
            case $variant in
                jit-native) flags='["-O2", "-g0", "-march=native", "-ffp-contract=fast"]' ;;
                jit-O3-nofma) flags='["-O3", "-g0", "-ffp-contract=off"]' ;;
                *) echo "unknown variant $variant" >&2; exit 2 ;;
            esac
            config=$snap/.jit-$variant
            mkdir -p "$config/dolfinx"
            printf '{"cffi_extra_compile_args": %s, "cache_dir": "%s/cache"}\n' \
                "$flags" "$config" >"$config/dolfinx/dolfinx_jit_options.json"
            env_args+=(XDG_CONFIG_HOME="$config")
            ;;
        *) echo "unknown variant $variant" >&2; exit 2 ;;
    esac
    log=$repo/out/shakeout/$variant.log
    echo "== $variant (log: $log)"
    (cd "$snap" && env "${env_args[@]}" "$python" -m pytest -q -p no:cacheprovider) >"$log" 2>&1 || true
    tail -n 3 "$log"
done
