#!/usr/bin/env bash
# Renders a scene on a Slurm cluster as a chain of three jobs:
#   1. lightcuts prepare: the lights and light trees, once, into OUTDIR/scene.prep;
#   2. a job array of N tiles (render --tile I/N --prepared --skip-existing), after 1 succeeded;
#   3. lightcuts merge into OUTDIR/frame.exr, after every tile succeeded.
# Prints the three job ids. OUTDIR must be on a file system every node sees at the same path
# (the scene's folder too). docs/slurm.md has the details.
#
#   scripts/slurm/render.sh SCENE.toml OUTDIR --tiles N [--cpus C] [--lightcuts BIN]
#                           [RENDER FLAGS...] [-- SBATCH OPTIONS...]
#
# RENDER FLAGS go to every tile's `lightcuts render` (--method, --width, --spp, --threshold...;
# --spp and --seed go to `prepare` too: the lights and the trees depend on them). SBATCH
# OPTIONS go to all three sbatch calls (--partition, --account, --time, --mem...). --cpus C
# (default 1) is each job's --cpus-per-task, which the jobs pass to lightcuts as --threads.
# Each tile renders every N-th row, so that the tiles cost about the same.
set -euo pipefail

usage() {
  sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

[ $# -ge 2 ] || usage
scene=$1
outdir=$2
shift 2
tiles=
cpus=1
bin=${LIGHTCUTS:-}
render_flags=()
sbatch_flags=()
prepare_flags=()
while [ $# -gt 0 ]; do
  case "$1" in
    --tiles) tiles=${2:?--tiles needs a number}; shift 2 ;;
    --cpus) cpus=${2:?--cpus needs a number}; shift 2 ;;
    --lightcuts) bin=${2:?--lightcuts needs a path}; shift 2 ;;
    --) shift; sbatch_flags=("$@"); break ;;
    --spp | --seed)
      prepare_flags+=("$1" "${2:?$1 needs a value}")
      render_flags+=("$1" "$2")
      shift 2 ;;
    --tile | --prepared | -o | --output | --skip-existing | --threads)
      echo "render.sh: $1 is set by the script" >&2; exit 2 ;;
    *) render_flags+=("$1"); shift ;;
  esac
done
case "$tiles" in
  '' | *[!0-9]* | 0) echo "render.sh: --tiles N needs a whole number N >= 1" >&2; exit 2 ;;
esac
case "$cpus" in
  '' | *[!0-9]* | 0) echo "render.sh: --cpus C needs a whole number C >= 1" >&2; exit 2 ;;
esac
[ -f "$scene" ] || { echo "render.sh: $scene: no such scene file" >&2; exit 2; }
command -v sbatch > /dev/null || { echo "render.sh: sbatch not found: is this a Slurm login node?" >&2; exit 2; }

# The lightcuts binary: --lightcuts, $LIGHTCUTS, one on PATH, else this checkout's release build.
if [ -z "$bin" ]; then
  bin=$(command -v lightcuts || true)
  [ -n "$bin" ] || bin="$(cd "$(dirname "$0")/../.." && pwd)/target/release/lightcuts"
fi
[ -x "$bin" ] || { echo "render.sh: $bin is not an executable lightcuts (build it, or pass --lightcuts)" >&2; exit 2; }

# Absolute paths: the jobs run on other nodes, from another working directory.
bin=$(realpath "$bin")
scene=$(realpath "$scene")
mkdir -p "$outdir"/logs "$outdir"/tiles "$outdir"/jobs
outdir=$(realpath "$outdir")
prep="$outdir/scene.prep"
frame="$outdir/frame.exr"

# Each job is a script in OUTDIR/jobs, so that a failed part can be resubmitted by hand
# (sbatch --array=3,7 OUTDIR/jobs/tiles.sh) and read before it runs.
quoted() { printf ' %q' "$@"; }
threads='--threads "${SLURM_CPUS_PER_TASK:-1}"'
cat > "$outdir/jobs/prepare.sh" << EOF
#!/usr/bin/env bash
set -euo pipefail
exec$(quoted "$bin" prepare "$scene" -o "$prep") ${prepare_flags[@]+$(quoted "${prepare_flags[@]}")} $threads
EOF
cat > "$outdir/jobs/tiles.sh" << EOF
#!/usr/bin/env bash
# Tile \$SLURM_ARRAY_TASK_ID of $tiles; complete tiles are left alone (--skip-existing).
set -euo pipefail
outdir=$(printf '%q' "$outdir")
i=\$SLURM_ARRAY_TASK_ID
exec$(quoted "$bin" render "$scene") -o "\$outdir/tiles/tile-\$i-of-$tiles.exr" --tile "\$i/$tiles" \\
  --prepared "\$outdir/scene.prep" --skip-existing ${render_flags[@]+$(quoted "${render_flags[@]}")} $threads
EOF
cat > "$outdir/jobs/merge.sh" << EOF
#!/usr/bin/env bash
# Merges the tiles there are: a missing one is reported by number.
set -euo pipefail
shopt -s nullglob
outdir=$(printf '%q' "$outdir")
tiles=("\$outdir"/tiles/tile-*-of-$tiles.exr)
exec$(quoted "$bin" merge -o "$frame") "\${tiles[@]}"
EOF
chmod +x "$outdir"/jobs/*.sh

common=(--parsable --cpus-per-task="$cpus" ${sbatch_flags[@]+"${sbatch_flags[@]}"})
# --parsable prints "id" or "id;cluster".
prepare_id=$(sbatch "${common[@]}" --job-name=lc-prepare \
  --output="$outdir/logs/prepare-%j.log" "$outdir/jobs/prepare.sh")
prepare_id=${prepare_id%%;*}
tiles_id=$(sbatch "${common[@]}" --job-name=lc-tiles --array="1-$tiles" \
  --dependency="afterok:$prepare_id" \
  --output="$outdir/logs/tile-%a-of-$tiles-%A.log" "$outdir/jobs/tiles.sh")
tiles_id=${tiles_id%%;*}
merge_id=$(sbatch "${common[@]}" --cpus-per-task=1 --job-name=lc-merge \
  --dependency="afterok:$tiles_id" \
  --output="$outdir/logs/merge-%j.log" "$outdir/jobs/merge.sh")
merge_id=${merge_id%%;*}

echo "prepare $prepare_id"
echo "tiles $tiles_id (array 1-$tiles)"
echo "merge $merge_id"
echo "logs in $outdir/logs, the frame will be $frame" >&2
