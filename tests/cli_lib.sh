# Shared helpers of the command-line tests (tests/cli/*.sh source this file).
# The caller sets `fail=0` first; die records a failure, expect checks one command.

die() { echo "FAIL: $*"; fail=1; }

# expect CODE PATTERN -- command...: exit code CODE and stderr+stdout matching PATTERN
expect() {
  local code="$1" pattern="$2"; shift 3
  local out rc
  out="$("$@" 2>&1)"; rc=$?
  [ "$rc" -eq "$code" ] || die "'$*' exited $rc, expected $code: $out"
  echo "$out" | grep -qE -- "$pattern" || die "'$*' output lacks /$pattern/: $out"
}

# has_command TREESWAY NAME: the program was built with this subcommand (render and view need
# the renderer, -DTREESWAY_BUILD_RENDER). 'treesway NAME --help' is no test: for an unknown
# NAME it prints the main help and exits 0.
has_command() { "$1" --help 2>/dev/null | grep -qE "^[[:space:]]+$2[[:space:]]"; }
