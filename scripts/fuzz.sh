#!/usr/bin/env bash
# A bounded run of every fuzz target (fuzz/, cargo-fuzz): each starts from its seeds
# (fuzz/seeds/TARGET: the bundled scene, OBJ and MTL, small EXR and sparse files rendered from
# it; the prepared-file target's inputs are changes to a file it prepares itself at start) and
# runs for FUZZ_SECONDS (default 45) seconds; the run fails on the first crash, panic,
# non-finite pixel, oversized allocation (over 2 GB) or input taking over 10 s, leaving the
# input in fuzz/artifacts/TARGET/ and printing how to reproduce it. Installs the nightly
# toolchain (minimal profile) and cargo-fuzz first if they are missing.
#
#   scripts/fuzz.sh [TARGET...]     # default: scene obj_mtl exr sparse prepared
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${FUZZ_SECONDS:-45}"
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scene obj_mtl exr sparse prepared)

if ! rustup run nightly rustc --version > /dev/null 2>&1; then
  echo "fuzz: installing the nightly toolchain (libFuzzer's sanitizer flags need it)" >&2
  rustup toolchain install nightly --profile minimal >&2
fi
if ! cargo fuzz --version > /dev/null 2>&1; then
  echo "fuzz: installing cargo-fuzz" >&2
  cargo install cargo-fuzz --locked >&2
fi

# The renderer's own lock file pins the fuzz build's dependencies too (cargo adds
# libfuzzer-sys to it); the fuzz crate keeps no lock file of its own in git.
[ -f fuzz/Cargo.lock ] || cp Cargo.lock fuzz/Cargo.lock

# The targets' scratch files (the readers take paths) go to target/ too, removed at the end.
# Runs of this script take turns: one that ended removed the folder under another's targets.
mkdir -p target
exec 9> target/fuzz.lock
flock 9
export TMPDIR="$PWD/target/fuzz-tmp"
mkdir -p "$TMPDIR"
trap 'rm -rf "$TMPDIR"' EXIT

# The corpora grow in target/, so that the committed seeds stay as they are.
for t in "${targets[@]}"; do
  corpus="target/fuzz-corpus/$t"
  mkdir -p "$corpus"
  # The text formats' keywords, so that mutations reach past the parsers.
  dict=()
  [ -f "fuzz/dicts/$t.dict" ] && dict=(-dict="fuzz/dicts/$t.dict")
  echo "fuzz: $t for $seconds s" >&2
  # No leak checks: safe Rust frees what it owns, and what LeakSanitizer reports is the
  # renders' per-thread scratch buffers, held in thread locals of a render's own thread pool,
  # whose threads exit (and free them) after the pool is dropped, sometimes after the check
  # (a scene input ran 140 s into a run, not reproducible on its own).
  cargo +nightly fuzz run "$t" "$corpus" "fuzz/seeds/$t" -- "${dict[@]}" \
    -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 \
    -detect_leaks=0 -print_final_stats=1 >&2
done
