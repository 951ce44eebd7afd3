#!/bin/bash
# Hostile sweep: every headless command over every shipped level, the fixtures and bad input.
# Run from the repository after `cargo build --release`: bash tests/hostile-sweep.sh (about 4 minutes).
# Flags a panic (101), a hang (timeout 20 s), an exit status other than 0, 1 or 2, an error of more
# than one line, or status 1 for bad input; clap's own errors (exit 2, with its usage hint) are counted apart.
B=${B:-$(pwd)/target/release/cobot}
R=$(pwd)
W=${W:-/tmp/cobot-sweep}; rm -rf $W; mkdir -p $W; cd $R
LOG=$W.log; : > $LOG
n=0; bad=0; clap=0
run() { # run [expect] -- cmd...
  local out=$W/out err=$W/err
  timeout 20 "$B" "$@" > $out 2> $err < /dev/null; local rc=$?
  n=$((n+1))
  local lines=$(wc -l < $err) why=""
  if [ $rc = 101 ] || grep -q panicked $err; then why="PANIC"
  elif [ $rc = 124 ]; then why="HANG"
  elif [ $rc != 0 ] && [ $rc != 2 ] && [ $rc != 1 ]; then why="RC$rc"
  elif [ $rc = 2 ] && head -1 $err | grep -q '^error: '; then why=""; clap=$((clap+1))   # clap's error, its usage and hint
  elif [ $rc != 0 ] && [ "$lines" != 1 ]; then why="LINES$lines"
  elif [ $rc = 1 ]; then why="RC1"
  fi
  echo "$rc	$why	$*	$(head -c 300 $err | tr '\n' '|')" >> $LOG
  [ -n "$why" ] && bad=$((bad+1))
}
LEVELS=$(ls levels/*.toml tests/fixtures/*.toml tests/fixtures/hostile/*.toml tests/fixtures/mixed-levels/*.toml)
EPIS=$(ls assets/*.jsonl tests/fixtures/hostile/*.jsonl)
MODELS="static replan goal joint bayes mcts static-skip"
HUMANS="none static greedy goal joint boltzmann random fickle static-skip"
for l in $LEVELS; do
  run solve $l; run solve $l --json; run levels $(dirname $l)
  run sim $l; run sim $l --json
  case $l in *serpentine*|*long-counter*|*hostile*|*mixed*) continue;; esac
  for m in $MODELS; do run sim $l --model $m --human goal; done
  for h in $HUMANS; do run sim $l --human $h --seed 3; done
  run sim $l --collisions none --model joint --human boltzmann
  run sim $l --record --episodes $W/eps
done
for d in levels tests/fixtures tests/fixtures/hostile tests/fixtures/mixed-levels; do
  run bench --levels $d --format csv; run solver-bench --levels $d --per-n 1 --items 2..3
done
cp -r $W/eps $W/eps-ok; cp $EPIS $W/eps/ 2>/dev/null
for e in $EPIS $(ls $W/eps/*.jsonl | head -20); do
  run replay $e --check; run replay $e --table; run analyze $e; run analyze $e --json
done
run episodes $W/eps; run episodes $W/eps --json; run analyze $W/eps --csv
run fit $W/eps --out $W/p1.toml; run fit assets --out $W/p2.toml
run gen --items 16 --size 16x15 --seed 1; run gen --items 2 --size 2x1
for s in open corridor doorway pantry; do run gen --style $s --items 4 --seed 2; done
run bench --per-n 2 --items 2..3 --matrix
# bad files, as a level and as an episode
printf '' > $W/empty.toml; cp $W/empty.toml $W/empty.jsonl
head -c 4096 /dev/urandom > $W/junk.toml; cp $W/junk.toml $W/junk.jsonl
mkfifo $W/fifo.toml $W/fifo.jsonl; mkdir -p $W/adir.toml $W/adir.jsonl
for f in $W/empty $W/junk $W/fifo $W/adir /dev/zero /dev/null $W/missing; do
  t=$f.toml; j=$f.jsonl; case $f in /dev/*) t=$f; j=$f;; esac
  run solve $t; run sim $t; run levels $t; run bench --levels $t; run solver-bench --levels $t --per-n 1
  run replay $j --check; run replay $j --table; run analyze $j; run fit $j --out $W/pf.toml
  run episodes $j; run sim levels/01-first-salad.toml --human profile:$t
  run sim levels/01-first-salad.toml --record $j
  run gen --items 2 --out $t
done
# huge and odd numbers in flags
for v in 0 -1 4294967296 18446744073709551616 99999999999999999999999 1e308 nan inf -inf '' ' ' x 0x10; do
  run sim 01-first-salad --seed "$v"; run sim 01-first-salad --beta "$v"; run sim 01-first-salad --deadline-ms "$v"
  run solve 01-first-salad --solve-timeout "$v"; run solve 01-first-salad --solve-memory "$v"
  run bench --per-n "$v" --items 2..2; run bench --threads "$v" --per-n 1 --items 2..2
  run bench --items "$v" --per-n 1; run bench --size "$v" --per-n 1
  run gen --items "$v"; run gen --size "$v"; run gen --seed "$v" --items 2
  run solver-bench --per-n "$v" --items 2..2; run sim 01-first-salad --rollouts "$v" --model mcts
  run sim 01-first-salad --budget-ms "$v" --model mcts
done
for v in 2..1 0..0 1..100 17..17 255x1 1x255 16x16 0x0 300x300; do
  run bench --items $v --per-n 1; run bench --size $v --per-n 1 --items 2..2; run gen --size $v --items 2; run solver-bench --items $v --per-n 1
done
# output that cannot be written: a full disk and a closed pipe
for c in "--help" "--version" "sim --help" "solve 01-first-salad" "sim 01-first-salad --json" "bench --per-n 1 --items 2..2" "levels" "episodes $W/eps-ok" "replay assets/sample-02-thesis-example.jsonl --check" "analyze $W/eps-ok" "gen --items 3" "solver-bench --per-n 1 --items 2..2"; do
  n=$((n+1)); timeout 20 "$B" $c > /dev/full 2> $W/err; rc=$?
  if [ $rc != 1 ] || [ "$(wc -l < $W/err)" != 1 ]; then bad=$((bad+1)); echo "$rc	FULL	$c	$(head -c 300 $W/err | tr '\n' '|')" >> $LOG; fi
  n=$((n+1)); timeout 20 "$B" $c 2> $W/err | head -c 1 > /dev/null; rc=${PIPESTATUS[0]}
  if [ $rc = 101 ] || [ $rc = 124 ] || [ -s $W/err ]; then bad=$((bad+1)); echo "$rc	PIPE	$c	$(head -c 300 $W/err | tr '\n' '|')" >> $LOG; fi
done
echo "runs=$n flagged=$bad clap-errors=$clap (exit 2; log: $LOG)"
