# Source this (". scripts/env.sh") to use the build tree: the CLI on PATH and the Python module
# on PYTHONPATH (import proprio). Run scripts/build.sh first.
_proprio_root="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")/.." && pwd)"
export PATH="$_proprio_root/build/bin:$PATH"
export PYTHONPATH="$_proprio_root/build/python${PYTHONPATH:+:$PYTHONPATH}"
unset _proprio_root
