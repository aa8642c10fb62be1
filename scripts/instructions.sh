#!/usr/bin/env bash
# Counts the instructions a render spends in its integrator, with callgrind: a figure that
# repeats to the instruction, for comparing two builds of the cut when the machine is too
# noisy for wall-clock ratios of a few percent (docs/benchmarks.md, "The cut's calls
# inlined"). Renders on one thread; counts only what runs inside the integrator's call per
# shading point (lightcuts) or per pixel (mdlc), not the scene's loading or Embree's build.
# Installs valgrind first if it is missing (apt-get; sudo only when not root).
#
#   scripts/instructions.sh LIGHTCUTS_BINARY SCENE.toml --method lightcuts|mdlc [RENDER FLAGS...]
#
# e.g. scripts/instructions.sh target/release/lightcuts scenes/cornell-box/scene.toml \
#          --method lightcuts --width 160 --height 120
set -euo pipefail

if [ $# -lt 4 ] || [ "$3" != "--method" ]; then
  echo "usage: $0 LIGHTCUTS_BINARY SCENE.toml --method lightcuts|mdlc [RENDER FLAGS...]" >&2
  exit 2
fi
bin=$1 scene=$2 method=$4
shift 4
case "$method" in
  lightcuts) function='lightcuts::render::lightcuts::Lightcuts::cut' ;;
  mdlc) function='<lightcuts::render::mdlc::Mdlc as lightcuts::render::integrator::PixelIntegrator>::pixel' ;;
  *) echo "$0: counts lightcuts or mdlc, not $method" >&2; exit 2 ;;
esac

if ! command -v valgrind > /dev/null; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  echo "instructions: installing valgrind" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends valgrind >&2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
valgrind --tool=callgrind --collect-atstart=no --toggle-collect="$function" \
  --callgrind-out-file="$work/callgrind.out" \
  "$bin" render "$scene" --method "$method" --threads 1 -o "$work/out.exr" --quiet "$@" \
  2> "$work/valgrind.log" || { cat "$work/valgrind.log" >&2; exit 1; }
count=$(sed -n 's/^==[0-9]*== Collected : \([0-9]*\)$/\1/p' "$work/valgrind.log")
if [ -z "$count" ] || [ "$count" -eq 0 ]; then
  echo "$0: nothing counted inside $function (inlined away, or no $method render?)" >&2
  exit 1
fi
echo "instructions inside $method's $( [ "$method" = mdlc ] && echo pixels || echo cuts ): $count"
