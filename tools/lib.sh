# Shared by tools/demo and tools/test: run tools/setup once per change of the setup script.
ensure_setup() {
  local root="$1"; shift
  if ! sha256sum --status -c "$root/.deps/setup.stamp" 2>/dev/null; then
    echo "== first run (or tools/setup changed): running tools/setup $*"
    "$root/tools/setup" --no-build "$@"
  fi
}
