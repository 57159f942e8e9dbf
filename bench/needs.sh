# Sourced by the bench scripts. scripts/setup.sh installs what the build and the tests need. The
# scripts here also need Python 3, and some need GNU time, LIGGGHTS or bc. A fresh Debian machine
# may lack them, so each script installs its own with
#   bench_needs COMMAND PACKAGE
# which installs the Debian PACKAGE (as root, or through sudo) when COMMAND is missing, and stops
# the script with exit status 3 if COMMAND is still missing after that.
bench_needs() {
  command -v "$1" > /dev/null 2>&1 && return 0
  local sudo=
  [[ $(id -u) -eq 0 ]] || sudo=sudo
  echo "$(basename "$0"): installing Debian's $2 (for $1)" >&2
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "$2" >&2 ||
    { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "$2" >&2; } ||
    true
  command -v "$1" > /dev/null 2>&1 || { echo "$(basename "$0"): $1 is missing and Debian's $2 did not install it" >&2; exit 3; }
}
