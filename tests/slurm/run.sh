#!/usr/bin/env bash
# Opt-in Slurm test (RODPERC_SLURM_TESTS=1 scripts/test.sh): installs Debian's slurm-wlm and
# munge, starts a one-node cluster on localhost (munged, slurmctld, slurmd; no systemd), submits
# the templates of jobs/ on sweeps/tiny.json and checks the stores:
#   1. jobs/sweep.sbatch runs the campaign to completion;
#   2. jobs/requeue.sbatch, sent USR1 while it runs, stops after its running tasks, requeues
#      itself and finishes the campaign in a later run;
#   3. jobs/chain.sh 2 submits two dependent jobs; the second resumes the first's store.
# Stops every daemon it started.
#   tests/slurm/run.sh BUILD_DIR
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$src/build}" && pwd)
bin="$build/rodperc"
[ -x "$bin" ] || { echo "slurm test: $bin missing (build first)" >&2; exit 1; }

need=()
for p in slurmctld slurmd slurm-client munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if ((${#need[@]})); then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
fi

work=$(mktemp -d /tmp/rodperc-slurm.XXXXXX)
pids=()
munged_started=0
# On every exit, success or failure: stop what this test started (the daemons, the job steps
# under its configuration, munged if it was not running before), remove its folder, and fail
# if anything it started is still alive.
cleanup() {
  local rc=$? survivors
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  pkill -f -- "$work" 2>/dev/null || true
  [ "$munged_started" = 1 ] && { pkill -x munged 2>/dev/null || true; }
  sleep 1
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  pkill -9 -f -- "$work" 2>/dev/null || true
  [ "$munged_started" = 1 ] && { pkill -9 -x munged 2>/dev/null || true; }
  sleep 0.5
  survivors=$( { for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && echo "$p"; done
                 pgrep -f -- "$work" || true
                 [ "$munged_started" = 1 ] && pgrep -x munged || true; } | sort -u | tr '\n' ' ')
  if [ -n "${survivors// /}" ]; then
    echo "slurm test: processes it started survived the cleanup: $survivors" >&2
    rc=1
  fi
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT

# munge: a key of our own, the daemon as user munge.
install -d -o munge -g munge -m 0755 /run/munge
[ -s /etc/munge/munge.key ] || { dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null;
  chown munge:munge /etc/munge/munge.key; chmod 0400 /etc/munge/munge.key; }
if ! pgrep -x munged >/dev/null; then
  munged_started=1
  su -s /bin/sh munge -c "/usr/sbin/munged --force" || /usr/sbin/munged --force
  pids+=("$(pgrep -x munged | head -n1)")
fi

mkdir -p "$work"/{state,spool,log}
conf="$work/slurm.conf"
cat > "$conf" <<CONF
ClusterName=rodperc-test
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=cred_expire=10
ProctrackType=proctrack/pgid
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=pmix
ReturnToService=2
MailProg=/bin/true
SlurmdParameters=config_overrides
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldPort=6917
SlurmdPort=6918
JobRequeue=1
# Job ids unique across runs of this test: pmix keeps /tmp/spmix_appdir_<uid>_<job>.<step>.
FirstJobId=$(( (RANDOM % 30000) * 10 + 1000 ))
NodeName=localhost CPUs=4 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$conf"
/usr/sbin/slurmctld -D -f "$conf" > "$work/log/ctld.out" 2>&1 &
pids+=($!)
sleep 2
/usr/sbin/slurmd -D -N localhost -f "$conf" > "$work/log/d.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do sinfo -h -o %T 2>/dev/null | grep -qE "idle|mixed" && break; sleep 1; done
sinfo

export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 RODPERC="$bin"
cd "$work"
wait_job() {  # job id, timeout s: waits until the job leaves the queue
  local t=0
  while squeue -h -j "$1" 2>/dev/null | grep -q .; do sleep 2; t=$((t + 2)); [ $t -lt "$2" ] || return 1; done
}
check_done() {  # store
  "$bin" status "$1" --json > "$work/status.json"
  /usr/bin/python3 -c "
import json, sys
j = json.load(open('$work/status.json'))
assert j['done'] == j['total'] and j['total'] > 0, j
print('slurm test: %s: %d/%d done' % ('$1', j['done'], j['total']))"
}

fail() { echo "slurm test FAILED: $*" >&2; tail -n 30 "$work"/*.out "$work"/log/*.log >&2 || true; exit 1; }

# 1. sweep.sbatch
jid=$(SWEEP="$src/sweeps/tiny.json" STORE="$work/a.h5" sbatch --parsable --ntasks=3 --time=30 \
      --export=ALL --output="$work/a-%j.out" "$src/jobs/sweep.sbatch")
wait_job "$jid" 300 || fail "sweep.sbatch did not finish"
check_done "$work/a.h5" || fail "sweep.sbatch store incomplete"

# 2. requeue.sbatch with a stop signal in the middle: stops, requeues itself, completes. A
# slower variant of tiny.json (longer runs) so that the signal lands while tasks run.
/usr/bin/python3 - "$src/sweeps/tiny.json" "$work/slow.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["name"] = "tiny-slow"
s["run"]["t_end_T"] = 60
json.dump(s, open(sys.argv[2], "w"))
PY
jid=$(SWEEP="$work/slow.json" STORE="$work/b.h5" sbatch --parsable --ntasks=3 --time=30 \
      --export=ALL --output="$work/b.out" "$src/jobs/requeue.sbatch")
for _ in $(seq 300); do [ -f "$work/b.h5" ] && break; sleep 0.2; done
sleep 3
scancel --batch --signal=USR1 "$jid" || true
sleep 40  # cred_expire=10: a requeued job restarts after ~20 s
wait_job "$jid" 400 || fail "requeue.sbatch did not finish"
check_done "$work/b.h5" || fail "requeue.sbatch store incomplete"
grep -q "requeueing" "$work/b.out" || fail "requeue.sbatch did not requeue itself after USR1"
echo "slurm test: requeue.sbatch stopped on USR1, requeued itself and finished the campaign"

# 3. chain.sh: two dependent jobs; the second finds the campaign done or finishes it.
out=$(SWEEP="$src/sweeps/tiny.json" STORE="$work/c.h5" "$src/jobs/chain.sh" 2 --ntasks=3 --time=30 \
      --output="$work/c-%j.out")
echo "$out"
last=$(echo "$out" | tail -n1 | awk '{print $2}')
wait_job "$last" 400 || fail "chain did not finish"
check_done "$work/c.h5" || fail "chain store incomplete"
echo "slurm test: all templates passed"
