#!/bin/bash
# An hour of `task2morph studio --demo --record` on a release build under Xvfb, ended by SIGINT.
set -u
# usage: [BIN=target/release/task2morph] [RERUN=rerun] [OUT_DIR=.] [HOUR_SECONDS=3600] demo_record_hour.sh
BIN=$(realpath "${BIN:-target/release/task2morph}")
cd "${OUT_DIR:-.}"
OUT=$PWD/session.rrd
rm -f "$OUT" .session.rrd.part
Xvfb :77 -screen 0 1400x900x24 >/dev/null 2>&1 &
XPID=$!
sleep 2
start=$(date +%s)
DISPLAY=:77 LIBGL_ALWAYS_SOFTWARE=1 "$BIN" studio --demo --record "$OUT" > studio.out 2> studio.err &
SPID=$!
echo "t_s,part_mb,rss_mb,threads" > samples.csv
while true; do
  now=$(date +%s); t=$((now-start))
  part=$(stat -c %s .session.rrd.part 2>/dev/null || echo 0)
  rss=$(awk '/VmRSS/{print $2}' /proc/$SPID/status 2>/dev/null || echo 0)
  thr=$(awk '/Threads/{print $2}' /proc/$SPID/status 2>/dev/null || echo 0)
  echo "$t,$(echo "scale=1; $part/1000000" | bc),$(echo "scale=1; $rss/1000" | bc),$thr" >> samples.csv
  if ! kill -0 $SPID 2>/dev/null; then echo "studio ended early at $t s" >> samples.csv; break; fi
  if [ $t -ge ${HOUR_SECONDS:-3600} ]; then kill -INT $SPID; break; fi
  sleep 60
done
wait $SPID; echo "exit $?" > exit_code
kill $XPID
ls -la "$OUT" >> exit_code
${RERUN:-rerun} rrd verify "$OUT" > verify.out 2>&1; echo "verify exit $?" >> verify.out
${RERUN:-rerun} rrd stats "$OUT" > stats.out 2>&1
