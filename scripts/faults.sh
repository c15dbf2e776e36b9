#!/usr/bin/env bash
# The fault-injection campaign of docs/reliability.md: provokes every fault
# below on experiments/smoke.yaml, checks after each one that what was stored
# is still valid (`skid verify`), lets skid recover (resume, rerun), and
# compares the finished results with an undisturbed run, file by file.
#
#   scripts/faults.sh                 # the full campaign, rewrites the table in docs/reliability.md
#   KILLS=5 TERMS=2 scripts/faults.sh --no-doc   # shorter, prints the table only
#
# Needs root for the tmpfs and read-only bind mounts (rows are marked
# "not run" otherwise). Every trial works in its own temporary folder.
set -uo pipefail
shopt -s nullglob

cd "$(dirname "$0")/.."
KILLS=${KILLS:-20}
TERMS=${TERMS:-5}
TRIALS=${TRIALS:-3}
SEED=${SEED:-$(date +%s)}
# bash reseeds RANDOM from the clock in every subshell, and each fault below
# runs in one ($(...)): each reseeds it from SEED and a salt of its own, and
# draws in its own shell (no $(...) around a draw), so SEED repeats a campaign.
reseed() { RANDOM=$((SEED + $1)); }
DOC=docs/reliability.md
WRITE_DOC=1
[ "${1:-}" = "--no-doc" ] && WRITE_DOC=0

# SKID_BIN: a skid binary built before (the build is skipped).
if [ -n "${SKID_BIN:-}" ]; then
  SKID=$SKID_BIN
else
  cargo build --release --locked --quiet || exit 1
  SKID=$PWD/target/release/skid
fi
SPEC=$PWD/experiments/smoke.yaml
WORK=$(mktemp -d /tmp/skid-faults.XXXXXX)
# Every mount the campaign made lies under $WORK; deepest first.
unmount_all() {
  awk -v w="$WORK" 'index($2, w) == 1 {print $2}' /proc/mounts | sort -r | xargs -r -n1 umount
}
cleanup() {
  unmount_all
  rm -rf "$WORK"
}
trap cleanup EXIT
ROWS=$WORK/rows.md
: >"$ROWS"
log() { echo "faults: $*" >&2; }

# One hash over every stored file of a results folder except job.yaml (the
# only file that may differ: wall time, host), SHA256SUMS included.
digest() {
  (cd "$1" && find . -type f ! -name job.yaml ! -name '.*' ! -name runs.csv ! -name curves.csv ! -name curves.csv.gz -print0 |
    sort -z | xargs -0 sha256sum | sha256sum | cut -c1-16)
}

# True if what is stored in $1 passes `skid verify` (or nothing is stored yet).
valid() {
  [ ! -e "$1/SHA256SUMS" ] && return 0
  "$SKID" verify --results "$1" >/dev/null 2>&1
}

run() { # results-dir [extra args...]; --checkpoint-every 20 unless given
  local r=$1 every=(--checkpoint-every 20)
  shift
  [[ " $* " == *" --checkpoint-every "* ]] && every=()
  "$SKID" run "$SPEC" --jobs 2 "${every[@]}" --results "$r" "$@"
}

half() { truncate -s $(($(stat -c %s "$1") / 2)) "$1"; } # cut a file in half

# `run` in the background as skid itself, so that $! is skid's pid (a
# backgrounded shell function is a subshell: a signal to it never reaches skid).
run_bg() { # results-dir log
  "$SKID" run "$SPEC" --jobs 2 --checkpoint-every 20 --results "$1" >"$2" 2>&1 &
}

# A fresh trial folder; prints its results path.
fresh() {
  local d
  d=$(mktemp -d "$WORK/t.XXXXXX")
  echo "$d/results"
}

# fault | provoked by | trials | skid said | hit | valid | identical ("-": not
# applicable). hit: in how many trials the fault really happened (the process
# was still running, the write really failed, the file really changed); a
# trial it missed proves nothing, so the row does not say "nothing" lost.
row() {
  local lost="nothing"
  if [ "$5" = "-" ]; then
    lost="not run"
  else
    for k in "$5" "$6" "$7"; do
      [ "$k" != "$3/$3" ] && [ "$k" != "-" ] && lost="**see notes**"
    done
  fi
  echo "| $1 | $2 | $3 | $4 | $5 | $6 | $7 | $lost |" >>"$ROWS"
  log "row: $1: hit $5, valid $6, identical $7"
}

# ---------------------------------------------------------------- reference
# Twice: the first run of a process pays one-time costs (cold caches), so the
# wall time the random moments are drawn from is the shorter one; and the two
# digests must agree, or "identical" below would mean nothing.
WALL=""
for _ in 1 2; do
  REF=$(fresh)
  t0=$(date +%s.%N)
  run "$REF" >/dev/null 2>&1 || { log "the reference run failed"; exit 1; }
  t=$(echo "$(date +%s.%N) - $t0" | bc)
  [ -z "$WALL" ] || [ "$(echo "$t < $WALL" | bc)" = 1 ] && WALL=$t
  d=$(digest "$REF")
  [ -z "${REF_DIGEST:-}" ] || [ "$d" = "$REF_DIGEST" ] ||
    { log "two undisturbed runs differ ($REF_DIGEST, $d)"; exit 1; }
  REF_DIGEST=$d
done
log "reference: $REF_DIGEST in ${WALL}s"

# A random moment in (5 %, 95 %) of the reference wall time, in seconds, in
# MOMENT (not printed: a draw in a subshell would not come from SEED).
moment() { MOMENT=$(echo "scale=3; $WALL * (5 + $1 / 10) / 100" | bc); }

# Finishes the run in $1 (resume), then 1 if its digest is the reference's.
recovered() {
  run "$1" "${@:2}" >/dev/null 2>&1 && [ "$(digest "$1")" = "$REF_DIGEST" ]
}

# ---------------------------------------------------------------- signals
# $1 signal, $2 trials, $3 how many signals per trial, $4 expected exit code
signals() {
  local sig=$1 n=$2 times=$3 want=$4 ok_valid=0 ok_same=0 codes=() alive=0 clean=0
  reseed "$(kill -l "$sig")"
  for _ in $(seq "$n"); do
    local r
    r=$(fresh)
    run_bg "$r" "$r.log"
    local pid=$!
    moment $((RANDOM % 900))
    sleep "$MOMENT"
    kill -0 "$pid" 2>/dev/null && alive=$((alive + 1))
    # 0.1 s apart: two signals sent at once coalesce into one pending signal,
    # and the second one's path (exit at once) would never be taken.
    for i in $(seq "$times"); do
      [ "$i" -gt 1 ] && sleep 0.1
      kill -s "$sig" "$pid" 2>/dev/null
    done
    wait "$pid"
    local code=$?
    codes+=("$code")
    [ "$code" = "$want" ] && grep -q 'interrupted: resume with `skid run' "$r.log" && clean=$((clean + 1))
    valid "$r" && ok_valid=$((ok_valid + 1))
    recovered "$r" && ok_same=$((ok_same + 1))
  done
  local said
  said="exit codes:$(printf '%s\n' "${codes[@]}" | sort | uniq -c | awk '{printf " %s ×%s", $2, $1}')"
  [ "$want" != "-" ] && said="$said; $clean stopped cleanly (checkpoint, \`interrupted: resume with …\`, exit $want)"
  # hit: the process was still running when the signal was sent.
  echo "$said|$alive/$n|$ok_valid/$n|$ok_same/$n"
}

IFS='|' read -r said h v s <<<"$(signals KILL "$KILLS" 1 -)"
row "SIGKILL during a run" "\`kill -9\` at a random moment in 5–95 % of the run (seed $SEED), then the same \`skid run\`" "$KILLS" "$said" "$h" "$v" "$s"
IFS='|' read -r said h v s <<<"$(signals TERM "$TERMS" 1 143)"
row "SIGTERM during a run" "\`kill -TERM\` at a random moment, then the same \`skid run\`" "$TERMS" "$said" "$h" "$v" "$s"
IFS='|' read -r said h v s <<<"$(signals INT "$TRIALS" 2 130)"
row "a second Ctrl-C" "two SIGINTs 0.1 s apart at a random moment" "$TRIALS" "$said" "$h" "$v" "$s"
IFS='|' read -r said h v s <<<"$(signals USR1 "$TRIALS" 1 138)"
row "SIGUSR1 (Slurm pre-emption warning)" "\`kill -USR1\` at a random moment" "$TRIALS" "$said" "$h" "$v" "$s"

# ---------------------------------------------------------------- full disk
# A tmpfs of $2 at $1 (created); 0 if it could be mounted.
small_disk() {
  mkdir -p "$1" && mount -t tmpfs -o "size=$2" tmpfs "$1" 2>/dev/null
}
grow_disk() { mount -o remount,size=200m "$1"; }

said_of() { # log file, pattern → a short excerpt of what skid said
  grep -o -m1 "$2" "$1" | head -c 160
}

full_disk() { # where: scratch | results
  local where=$1 ok_valid=0 ok_same=0 said="" n=$TRIALS hit=0
  for _ in $(seq "$n"); do
    local r d
    r=$(fresh)
    d=$(dirname "$r")
    if [ "$where" = scratch ]; then
      # Checkpoints (~760 kB each) do not fit twice in 1.2 MB.
      small_disk "$d/scratch/results" 1200k || { echo "not run: cannot mount tmpfs|-|-|-"; return; }
      run "$r" >"$r.log" 2>&1
    else
      # Seed 0's results (~180 kB) fit, a second job's do not.
      small_disk "$r" 250k || { echo "not run: cannot mount tmpfs|-|-|-"; return; }
      run "$r" --seeds 0 >/dev/null 2>&1
      run "$r" >"$r.log" 2>&1
    fi
    local code=$?
    said="exit $code: $(said_of "$r.log" 'No space left on device[^;]*'); hint: $(said_of "$r.log" 'the disk (or quota) is full')"
    [ $code != 0 ] && grep -q 'No space left on device' "$r.log" && hit=$((hit + 1))
    valid "$r" && ok_valid=$((ok_valid + 1))
    local disk
    disk=$([ "$where" = scratch ] && echo "$d/scratch/results" || echo "$r")
    grow_disk "$disk"
    recovered "$r" && ok_same=$((ok_same + 1))
    umount "$disk"
  done
  echo "$said|$hit/$n|$ok_valid/$n|$ok_same/$n"
}

IFS='|' read -r said h v s <<<"$(full_disk scratch)"
row "full disk during a checkpoint write" "scratch folder on a 1.2 MB tmpfs; then \`mount -o remount,size=200m\` and the same \`skid run\`" "$TRIALS" "$said" "$h" "$v" "$s"
IFS='|' read -r said h v s <<<"$(full_disk results)"
row "full disk during a result write" "results folder on a 250 kB tmpfs holding seed 0; the next job's publish copy fails; then grow it and rerun" "$TRIALS" "$said" "$h" "$v" "$s"

# The same with a file-size limit, which needs no root.
ulimit_fault() { # limit-kB extra-args...
  local kb=$1 ok_valid=0 ok_same=0 said="" n=$TRIALS hit=0
  shift
  for _ in $(seq "$n"); do
    local r
    r=$(fresh)
    run "$r" --seeds 0 >/dev/null 2>&1
    # SIGXFSZ keeps its default (killing) action: skid must ignore it itself.
    (ulimit -f "$kb"; run "$r" "$@" >"$r.log" 2>&1)
    local code=$?
    said="exit $code: $(said_of "$r.log" '[a-z.]*: File too large')"
    [ $code != 0 ] && grep -q 'File too large' "$r.log" && hit=$((hit + 1))
    valid "$r" && ok_valid=$((ok_valid + 1))
    recovered "$r" "$@" && ok_same=$((ok_same + 1))
  done
  echo "$said|$hit/$n|$ok_valid/$n|$ok_same/$n"
}
IFS='|' read -r said h v s <<<"$(ulimit_fault 200)"
row "file-size limit during a checkpoint write" "\`ulimit -f 200\` (kB) after seed 0 finished" "$TRIALS" "$said" "$h" "$v" "$s"
IFS='|' read -r said h v s <<<"$(ulimit_fault 80 --checkpoint-every 0)"
row "file-size limit during a result write" "\`ulimit -f 80\`, no checkpoints: \`params.safetensors\` (93 kB) fails" "$TRIALS" "$said" "$h" "$v" "$s"

# ---------------------------------------------------------------- read-only
read_only() {
  local ok_valid=0 ok_same=0 said="" n=$TRIALS hit=0
  for _ in $(seq "$n"); do
    local r
    r=$(fresh)
    run "$r" --seeds 0 >/dev/null 2>&1
    mount --bind "$r" "$r" 2>/dev/null && mount -o remount,bind,ro "$r" ||
      { echo "not run: cannot bind-mount|-|-|-"; return; }
    local t0 t
    t0=$(date +%s.%N)
    run "$r" >"$r.log" 2>&1
    local code=$?
    t=$(echo "$(date +%s.%N) - $t0" | bc)
    said="exit $code after ${t:0:4} s, before training: $(said_of "$r.log" 'is not writable: Read-only file system')"
    [ $code != 0 ] && grep -q 'Read-only file system' "$r.log" && hit=$((hit + 1))
    valid "$r" && ok_valid=$((ok_valid + 1))
    umount "$r"
    recovered "$r" && ok_same=$((ok_same + 1))
  done
  echo "$said|$hit/$n|$ok_valid/$n|$ok_same/$n"
}
IFS='|' read -r said h v s <<<"$(read_only)"
row "read-only results folder" "read-only bind mount of the results folder holding seed 0 (as root \`chmod\` stops nothing); then unmount and rerun" "$TRIALS" "$said" "$h" "$v" "$s"

# ---------------------------------------------------------------- corruption
# Interrupts a run so that checkpoints exist, then damages them with $1.
corrupt() { # truncate | digit | both
  local how=$1 ok_valid=0 ok_same=0 said="" n=$TRIALS hit=0
  for _ in $(seq "$n"); do
    local r
    r=$(fresh)
    run_bg "$r" /dev/null
    local pid=$!
    until compgen -G "$(dirname "$r")/scratch/results/smoke/*/ckpt/checkpoint.prev.json" >/dev/null; do
      kill -0 $pid 2>/dev/null || break
      sleep 0.01
    done
    kill -TERM $pid
    wait $pid
    local stopped=$?
    local before after
    before=$(cat "$(dirname "$r")"/scratch/results/smoke/*/ckpt/checkpoint*.json 2>/dev/null | sha256sum)
    for c in "$(dirname "$r")"/scratch/results/smoke/*/ckpt/checkpoint.json; do
      case $how in
        truncate) half "$c" ;;
        digit) sed -i 's/"iteration":\([0-9]\)/"iteration":9\1/' "$c" ;;
        both) truncate -s 10 "$c"; truncate -s 0 "${c%.json}.prev.json" ;;
      esac
    done
    after=$(cat "$(dirname "$r")"/scratch/results/smoke/*/ckpt/checkpoint*.json 2>/dev/null | sha256sum)
    # hit: the run stopped on SIGTERM, and a checkpoint was really damaged
    # (the sed matched).
    [ $stopped = 143 ] && [ "$before" != "$after" ] && hit=$((hit + 1))
    run "$r" >"$r.log" 2>&1
    local code=$?
    said="exit $code; $(said_of "$r.log" 'ignoring checkpoint [^ ]*: [^;]*' | sed 's|/tmp/[^ ]*/||'); then \"$(said_of "$r.log" 'resuming from the previous checkpoint\|no valid checkpoint in [^:]*: the job starts from scratch' | sed 's|/tmp/[^ ]*/||')\""
    valid "$r" && ok_valid=$((ok_valid + 1))
    [ $code = 0 ] && [ "$(digest "$r")" = "$REF_DIGEST" ] && ok_same=$((ok_same + 1))
  done
  echo "$said|$hit/$n|$ok_valid/$n|$ok_same/$n"
}
IFS='|' read -r said h v s <<<"$(corrupt truncate)"
row "truncated checkpoint" "SIGTERM once two checkpoints exist, cut the newest of each job, resume" "$TRIALS" "$said" "$h" "$v" "$s"
IFS='|' read -r said h v s <<<"$(corrupt digit)"
row "corrupted checkpoint (valid JSON)" "one digit of \`iteration\` changed in the newest checkpoint of each job, resume" "$TRIALS" "$said" "$h" "$v" "$s"
IFS='|' read -r said h v s <<<"$(corrupt both)"
row "both checkpoints corrupted" "newest truncated to 10 bytes, previous to 0, resume" "$TRIALS" "$said" "$h" "$v" "$s"

truncated_csv() {
  local ok_valid=0 ok_same=0 said="" n=$TRIALS hit=0
  for _ in $(seq "$n"); do
    local r victim
    r=$(fresh)
    run "$r" >/dev/null 2>&1
    victim=$(find "$r/smoke" -name curve.csv | sort | head -1)
    [ -s "$victim" ] && half "$victim" && hit=$((hit + 1))
    local v c
    "$SKID" verify --results "$r" >"$r.verify" 2>&1
    v=$?
    "$SKID" collect "$SPEC" --results "$r" >"$r.collect" 2>&1
    c=$?
    said="verify exit $v: \`$(grep -o -m1 'CHANGED' "$r.verify")\` the file; collect exit $c: $(said_of "$r.collect" 'differs from SHA256SUMS (truncated or changed)'), writes no table"
    # Found by both, and no table written: the damage is reported, not spread.
    [ $v = 1 ] && [ $c = 1 ] && [ ! -e "$r/smoke/runs.csv" ] && ok_valid=$((ok_valid + 1))
    rm -rf "$(dirname "$victim")"
    recovered "$r" && ok_same=$((ok_same + 1))
  done
  echo "$said|$hit/$n|$ok_valid/$n|$ok_same/$n"
}
IFS='|' read -r said h v s <<<"$(truncated_csv)"
row "truncated CSV in results/" "cut one job's \`curve.csv\` in half; \`skid verify\`, \`skid collect\`; then delete that job folder and rerun" "$TRIALS" "$said (column 6: found by both)" "$h" "$v" "$s"

# ---------------------------------------------------------------- NaN
nan_job() {
  local ok_valid=0 ok_same=0 said="" n=$TRIALS hit=0
  reseed 100
  for _ in $(seq "$n"); do
    local r
    r=$(fresh)
    SKID_TEST_INJECT_NAN_AT=$((50 + RANDOM % 150)):kl_d run "$r" >"$r.log" 2>&1
    local code=$? c
    "$SKID" collect "$SPEC" --results "$r" >"$r.collect" 2>&1
    c=$?
    said="exit $code: $(said_of "$r.log" 'training iteration [0-9]*: the KL_d term became NaN') (with the job id); collect exit $c: \"$(said_of "$r.collect" '[0-9] failed')\""
    [ $code != 0 ] && grep -q 'the KL_d term became NaN' "$r.log" && hit=$((hit + 1))
    [ -z "$(ls "$r/smoke")" ] && valid "$r" && ok_valid=$((ok_valid + 1))
    recovered "$r" && ok_same=$((ok_same + 1))
  done
  echo "$said|$hit/$n|$ok_valid/$n|$ok_same/$n"
}
IFS='|' read -r said h v s <<<"$(nan_job)"
row "NaN in a job" "test-only hook \`SKID_TEST_INJECT_NAN_AT=<random 50–199>:kl_d\`; then rerun without it" "$TRIALS" "$said" "$h" "$v" "$s"

# ---------------------------------------------------------------- kill while publishing
publish_kill() {
  local ok_valid=0 ok_same=0 said="" n=$TRIALS hit=0
  for _ in $(seq "$n"); do
    local r
    r=$(fresh)
    SKID_TEST_ABORT_AT=before-publish run "$r" >"$r.log" 2>&1
    local code=$?
    # Hashes recorded, no job folder: the window a SIGKILL once hit.
    [ $code != 0 ] && [ -s "$r/SHA256SUMS" ] && [ -z "$(ls "$r/smoke")" ] && hit=$((hit + 1))
    "$SKID" verify --results "$r" >"$r.verify" 2>&1 && ok_valid=$((ok_valid + 1))
    said="exit $code (abort); verify: \"$(said_of "$r.verify" 'took its [0-9]* entries out of SHA256SUMS again')\""
    recovered "$r" && ok_same=$((ok_same + 1))
  done
  echo "$said|$hit/$n|$ok_valid/$n|$ok_same/$n"
}
IFS='|' read -r said h v s <<<"$(publish_kill)"
row "kill between hashing and publishing" "test-only hook \`SKID_TEST_ABORT_AT=before-publish\` aborts after \`SHA256SUMS\` is updated, before the job folder's rename; \`skid verify\`, then the same \`skid run\`" "$TRIALS" "$said" "$h" "$v" "$s"

nan_data() {
  local d out
  d=$(mktemp -d "$WORK/t.XXXXXX")
  printf 'demo,t,x\na,0,0.0\na,1,0.5\na,2,NaN\nb,0,1\nb,1,2\nb,2,3\n' >"$d/bad.csv"
  "$SKID" train --data-csv "$d/bad.csv" --out "$d/out" >"$d/log" 2>&1
  local code=$?
  out="exit $code: \"$(said_of "$d/log" 'row [0-9]*, column [0-9]* ([^)]*): [^;]*')\""
  local ok=0 hit=0
  [ $code = 1 ] && [ ! -e "$d/out/summary.json" ] && ok=1
  grep -q 'NaN' "$d/log" && hit=1
  echo "$out|$hit/1|$ok/1|-"
}
IFS='|' read -r said h v s <<<"$(nan_data)"
row "NaN in input data" "a recordings CSV with \`NaN\` in row 4, \`skid train --data-csv\`" 1 "$said; nothing trained" "$h" "$v" "$s"

# ---------------------------------------------------------------- concurrency
concurrent() { # how many runs at once
  local k=$1 ok_valid=0 ok_same=0 said="" n=$TRIALS ran_all="" hit=0 failed_all=0
  for _ in $(seq "$n"); do
    local r pids=() ran=0
    r=$(fresh)
    for i in $(seq "$k"); do
      "$SKID" run "$SPEC" --jobs 1 --checkpoint-every 20 --results "$r" >"$r.$i.log" 2>&1 &
      pids+=($!)
    done
    # hit: all k were running at once half a second in (a job takes seconds).
    sleep 0.5
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=$((alive + 1)); done
    [ $alive = "$k" ] && hit=$((hit + 1))
    local fails=0
    for p in "${pids[@]}"; do wait "$p" || fails=$((fails + 1)); done
    failed_all=$((failed_all + fails))
    for i in $(seq "$k"); do
      local m
      m=$(grep -o 'smoke: [0-9]* ran' "$r.$i.log" | grep -o '[0-9]*' | head -1)
      ran=$((ran + ${m:-0}))
    done
    ran_all="$ran_all $ran"
    valid "$r" && [ $fails = 0 ] && ok_valid=$((ok_valid + 1))
    [ "$(digest "$r")" = "$REF_DIGEST" ] && [ $ran = 3 ] && ok_same=$((ok_same + 1))
  done
  echo "jobs trained per trial (3 = each once):$ran_all; $failed_all of $((k * n)) processes exited non-zero|$hit/$n|$ok_valid/$n|$ok_same/$n"
}
IFS='|' read -r said h v s <<<"$(concurrent 2)"
row "two concurrent \`skid run\`s" "2 × \`skid run smoke.yaml --jobs 1\` on one folder at once" "$TRIALS" "$said" "$h" "$v" "$s"
IFS='|' read -r said h v s <<<"$(concurrent 3)"
row "three concurrent \`skid run\`s" "3 × the same at once" "$TRIALS" "$said" "$h" "$v" "$s"

# ---------------------------------------------------------------- table
{
  # SKID_BIN_COMMIT: the commit whose sources SKID_BIN was built from.
  built=${SKID_BIN_COMMIT:-$(git rev-parse --short HEAD)}
  echo "Run of \`scripts/faults.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC'); skid built from the sources of commit \`$built\`; KILLS=$KILLS TERMS=$TERMS TRIALS=$TRIALS, random seed $SEED; $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at the end."
  echo "Undisturbed reference: \`skid run experiments/smoke.yaml --jobs 2 --checkpoint-every 20\`, ${WALL:0:4} s, result digest \`$REF_DIGEST\` (SHA-256 over every stored file but \`job.yaml\`, hidden files and the tables \`collect\` writes, \`SHA256SUMS\` included)."
  echo
  echo "| fault | provoked by | trials | what skid said | fault really happened | stored files valid after the fault | results identical to the undisturbed run after recovery | lost |"
  echo "|---|---|---|---|---|---|---|---|"
  cat "$ROWS"
} >"$WORK/table.md"
cat "$WORK/table.md"

if [ $WRITE_DOC = 1 ]; then
  python3 - "$DOC" "$WORK/table.md" <<'EOF'
import sys
doc, table = sys.argv[1], open(sys.argv[2]).read()
text = open(doc).read()
begin, end = "<!-- faults:begin -->\n", "<!-- faults:end -->"
a, b = text.index(begin) + len(begin), text.index(end)
open(doc, "w").write(text[:a] + table + text[b:])
EOF
  log "table written to $DOC"
fi
