# Shared settings of env/bootstrap, env/run and env/check-dockerfile (sourced, not executed).
HYDROFOLD_REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
HYDROFOLD_PACKAGES="$HYDROFOLD_REPO/env/debian-packages.txt"
# Cache outside the work tree: the trixie root, its stamp and the FEniCS JIT cache.
HYDROFOLD_CACHE="${HYDROFOLD_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/hydrofold}"
HYDROFOLD_ROOT="$HYDROFOLD_CACHE/trixie-root"
HYDROFOLD_STAMP="$HYDROFOLD_CACHE/trixie-root.stamp"
HYDROFOLD_JIT_CACHE="$HYDROFOLD_CACHE/jit"
HYDROFOLD_MIRROR="${HYDROFOLD_MIRROR:-http://deb.debian.org/debian}"

# Package names, comments and blank lines stripped.
package_names() { sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' "$HYDROFOLD_PACKAGES"; }

package_list_hash() { package_names | sha256sum | cut -d' ' -f1; }

# True when this host's python3 already has dolfinx >= 0.9 (Debian 13, conda, the image).
host_has_dolfinx() {
    [ "${HYDROFOLD_FORCE_ROOT:-0}" = 1 ] && return 1
    python3 - <<'PY' 2>/dev/null
import sys
import dolfinx
major, minor = (int(x) for x in dolfinx.__version__.split(".")[:2])
sys.exit(0 if (major, minor) >= (0, 9) else 1)
PY
}

root_is_current() {
    [ -f "$HYDROFOLD_STAMP" ] && [ "$(cat "$HYDROFOLD_STAMP")" = "$(package_list_hash)" ]
}
