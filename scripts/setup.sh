#!/usr/bin/env bash
# Set up evakit on a fresh machine: uv, the virtual environment, and (only when missing) the
# Debian packages for headless OpenGL (EGL and OSMesa). Safe to run again: it does nothing
# that is already done.
set -euo pipefail
cd "$(dirname "$0")/.."

say() { printf 'setup: %s\n' "$*" >&2; }

# 1. uv
if command -v uv >/dev/null 2>&1; then
  UV=$(command -v uv)
elif [ -x "$HOME/.local/bin/uv" ]; then
  UV="$HOME/.local/bin/uv"
else
  say "uv not found; installing it from PyPI into the user site (pip install --user uv)"
  python3 -m pip install --quiet --user uv 2>/dev/null || python3 -m pip install --quiet uv
  UV=$(command -v uv || echo "$HOME/.local/bin/uv")
fi

# 2. headless OpenGL libraries (EGL first, OSMesa as the fallback)
have_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
missing=()
have_lib 'libEGL.so.1' || missing+=(libegl1)
have_lib 'libEGL_mesa.so.0' || missing+=(libegl-mesa0)
have_lib 'libGL.so.1' || missing+=(libgl1)
have_lib 'libOSMesa.so' || missing+=(libosmesa6)
if [ ${#missing[@]} -gt 0 ]; then
  say "headless OpenGL libraries missing: ${missing[*]}; installing them with apt-get"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
      say "not root and no sudo: install these Debian packages yourself: ${missing[*]}"
      exit 1
    fi
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# 3. the virtual environment, exactly as locked
"$UV" sync --frozen --quiet
touch .venv/.evakit-ready
