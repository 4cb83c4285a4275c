# Shell helpers shared by tools/setup.sh, tools/lint.sh and tools/fuzz.sh (sourced, not run).
# Each is idempotent and cheap when there is nothing to do.

# apt_ensure PKG...: install the Debian packages that are not installed yet (root, or sudo).
apt_ensure() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "[setup] installing Debian packages: ${missing[*]}"
  local sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# venv_ensure: .venv/ with the interpreter on PATH (Debian's python3 on a stock machine), or
# QUADCTL_PYTHON.
venv_ensure() {
  local py=${QUADCTL_PYTHON:-python3}
  if [ ! -x .venv/bin/python ]; then
    echo "[setup] creating .venv with $($py --version 2>&1)"
    "$py" -m venv .venv
  fi
}

# pip_requirements FILE [PIP OPTIONS...]: install FILE into .venv/, again only when FILE changed.
pip_requirements() {
  local file=$1
  shift
  local stamp want
  stamp=".venv/.$(basename "$file").sha"
  want=$(sha256sum "$file" | cut -d' ' -f1)
  if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "[setup] installing Python packages from $file"
    .venv/bin/python -m pip install -q --disable-pip-version-check "$@" -r "$file"
    echo "$want" > "$stamp"
  fi
}
