# lib_e2e.sh - shared helpers of the end-to-end scripts (sourced, not run).
set -u
: "${UMBRA_RENDER:?}" "${UMBRA_SOURCE_DIR:?}" "${UMBRA_EXRCHECK:?}" "${UMBRA_TMP:?}"
T="$UMBRA_TMP/$(basename "$0" .sh)"
rm -rf "$T" && mkdir -p "$T"
fails=0
# 1 when the programs are built with sanitizers (cmake -DUMBRA_SANITIZE=ON): their runtimes
# reserve terabytes of address space, so no ulimit -v, and must come first among the libraries
sanitized=$([ "${UMBRA_SANITIZED:-0}" = 1 ] && echo 1 || echo 0)
# preload LIB: the LD_PRELOAD value that loads LIB into umbra-render (the sanitizer runtime
# first when there is one, as it requires)
preload() {
  if ((sanitized)); then
    echo "$(ldd "$UMBRA_RENDER" | awk '/libasan/ {print $3}') $1"
  else
    echo "$1"
  fi
}
pass() { echo "ok: $*"; }
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
finish() {
  if ((fails)); then echo "$fails failure(s)"; exit 1; fi
  echo "all checks passed"; exit 0
}
# A tiny scene used by several scripts.
small_scene() {
  cat > "$T/small.yaml" <<YAML
camera: {model: pinhole, distance: 40, fov: 45, inclination: 80}
image: {width: 48, height: 27, samples: 2}
disk: {outer: 20, temperature: 8000}
output: {path: $T/small.exr}
YAML
}
