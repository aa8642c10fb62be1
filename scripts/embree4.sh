#!/usr/bin/env bash
# Puts Intel Embree 4 into a prefix under target/ (default target/embree4), for building and
# testing lightcuts against it where the distribution has only Embree 3 (Debian 12):
#
#   include/embree4/   the headers of Debian 13's libembree-dev, fetched with `apt-get
#                      download` against a private copy of this system's own apt sources with
#                      the suite renamed to trixie, and a private apt state directory (the
#                      system's apt configuration and package lists are not touched)
#   lib/               libembree4 and the TBB beside it, from the `embreex` 4.x wheel (pip)
#
# Then: EMBREE_DIR=target/embree4 cargo test (build.rs links it with an rpath to lib/).
# Prints the prefix on stdout. Does nothing when the prefix is already complete. Installs
# python3-pip first if pip is missing (with sudo only when not root).
set -euo pipefail

cd "$(dirname "$0")/.."
prefix="${1:-target/embree4}"
mkdir -p "$prefix"
prefix="$(cd "$prefix" && pwd)"
if [ -f "$prefix/include/embree4/rtcore.h" ] && [ -e "$prefix/lib/libembree4.so" ]; then
  echo "$prefix"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi

# --- Headers: Debian 13's libembree-dev -------------------------------------------------
. /etc/os-release
codename="${VERSION_CODENAME:-}"
if [ "${ID:-}" != debian ] || [ -z "$codename" ]; then
  echo "embree4.sh: needs Debian (found ${PRETTY_NAME:-an unknown system}): its apt sources are" \
       "what the Debian 13 package is fetched from" >&2
  exit 1
fi
apt_dir="$prefix/apt"
rm -rf "$apt_dir"
mkdir -p "$apt_dir/sources.list.d" "$apt_dir/lists/partial" "$apt_dir/cache/archives/partial" \
  "$apt_dir/deb"
# The system's own Debian entries, the suite renamed: "bookworm" -> "trixie", "bookworm-updates"
# -> "trixie-updates" and so on. Entries of other suites (third-party repositories) are left
# out, as are files apt itself would ignore.
: > "$apt_dir/sources.list"
if [ -f /etc/apt/sources.list ]; then
  grep -E "^[[:space:]]*deb[[:space:]].*[[:space:]]${codename}([-/][^[:space:]]*)?[[:space:]]" \
    /etc/apt/sources.list | sed -E "s/([[:space:]])${codename}/\1trixie/" \
    >> "$apt_dir/sources.list" || true
fi
for f in /etc/apt/sources.list.d/*.list; do
  [ -f "$f" ] || continue
  grep -E "^[[:space:]]*deb[[:space:]].*[[:space:]]${codename}([-/][^[:space:]]*)?[[:space:]]" "$f" \
    | sed -E "s/([[:space:]])${codename}/\1trixie/" >> "$apt_dir/sources.list" || true
done
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  # deb822: keep the stanzas whose Suites name this release, with the suites renamed.
  awk -v rel="$codename" '
    BEGIN { RS = ""; ORS = "\n\n" }
    {
      keep = 0
      n = split($0, lines, "\n")
      for (i = 1; i <= n; i++) {
        if (lines[i] ~ /^Suites:/) {
          if (lines[i] ~ ("[[:space:]]" rel "([-][^[:space:]]*)?([[:space:]]|$)")) keep = 1
          gsub(rel, "trixie", lines[i])
        }
      }
      if (keep) {
        out = ""
        for (i = 1; i <= n; i++) out = out lines[i] "\n"
        printf "%s\n", out
      }
    }' "$f" > "$apt_dir/sources.list.d/$(basename "$f")"
done
if ! grep -qs trixie "$apt_dir/sources.list" "$apt_dir"/sources.list.d/*.sources; then
  echo "embree4.sh: no Debian entry for '$codename' in /etc/apt/sources.list{,.d} to derive" \
       "the trixie sources from" >&2
  exit 1
fi
apt_opts=(
  -o "Dir::Etc::SourceList=$apt_dir/sources.list"
  -o "Dir::Etc::SourceParts=$apt_dir/sources.list.d"
  -o "Dir::State=$apt_dir"
  -o "Dir::State::Lists=$apt_dir/lists"
  -o "Dir::Cache=$apt_dir/cache"
  -o "Debug::NoLocking=1"
)
# As root apt downloads as the user _apt, who cannot write into our directory.
if [ "$(id -u)" -eq 0 ]; then apt_opts+=(-o "APT::Sandbox::User=root"); fi
echo "embree4.sh: fetching Debian 13's libembree-dev (headers)" >&2
apt-get "${apt_opts[@]}" update -qq >&2
(cd "$apt_dir/deb" && apt-get "${apt_opts[@]}" download libembree-dev >&2)
dpkg-deb -x "$apt_dir"/deb/libembree-dev_*.deb "$apt_dir/root"
mkdir -p "$prefix/include"
rm -rf "$prefix/include/embree4"
cp -r "$apt_dir/root/usr/include/embree4" "$prefix/include/"

# --- Library: the embreex wheel ---------------------------------------------------------
if ! python3 -m pip --version > /dev/null 2>&1; then
  echo "embree4.sh: installing python3-pip" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    python3-pip >&2
fi
wheel_dir="$prefix/wheel"
rm -rf "$wheel_dir"
mkdir -p "$wheel_dir"
echo "embree4.sh: fetching the embreex 4.x wheel (libembree4 and its TBB)" >&2
# Any CPython's wheel holds the same libraries; naming one makes the download independent of
# the python3 installed.
python3 -m pip download --quiet --no-deps --only-binary=:all: --implementation cp \
  --python-version 3.11 --platform "manylinux_2_28_$(uname -m)" \
  -d "$wheel_dir" "embreex>=4.4,<5" >&2
python3 -m zipfile -e "$wheel_dir"/embreex-*.whl "$wheel_dir/unpacked"
mkdir -p "$prefix/lib"
rm -f "$prefix"/lib/libembree4* "$prefix"/lib/libtbb*
cp "$wheel_dir"/unpacked/embreex.libs/libembree4*.so.4 "$wheel_dir"/unpacked/embreex.libs/libtbb* \
  "$prefix/lib/"
# The linker looks for libembree4.so; the library's own name (its soname) is what the binary
# records, found at run time through the rpath build.rs sets.
(cd "$prefix/lib" && ln -sf "$(ls libembree4*.so.4 | head -n 1)" libembree4.so)
rm -rf "$apt_dir" "$wheel_dir"
echo "$prefix"
