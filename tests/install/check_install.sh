#!/usr/bin/env bash
# install.tree: `cmake --install` of this build into a prefix that is then moved elsewhere; the moved
# bin/rfulab generates from its own share/rfulab (not the source tree baked in as a fallback), and a small
# project of its own (consumer/) is configured with find_package(rfulab CONFIG), built and run against it.
# usage: check_install.sh <build dir> <work dir> <version> <c++ compiler> [<compiler launcher>]
set -euo pipefail
build=$1 work=$2 version=$3 cxx=$4 launcher=${5:-}
here=$(cd "$(dirname "$0")" && pwd)
fail() {
  echo "FAIL: $*"
  exit 1
}
unset RFULAB_DATA_DIR
rm -rf "$work"
mkdir -p "$work"

# The install tree, moved: every path in it must be relative.
cmake --install "$build" --prefix "$work/first" > "$work/install.log"
mv "$work/first" "$work/prefix"
p=$work/prefix
data=$p/share/rfulab
for f in bin/rfulab include/rfu/quat.h include/dataset/dataset.h include/simgen/scenario/scenario.h include/eval/score.h include/estimate/estimate.h \
         include/study/study.h include/rfulab/version.h include/rfulab/resources.h share/doc/rfulab/LICENSE \
         share/rfulab/models/gimbal.xml share/rfulab/simgen/scenarios/quick_gimbal.yaml \
         share/rfulab/study/sweeps/sensor_grade.yaml share/rfulab/eval/plots/sweep.py; do
  [ -f "$p/$f" ] || fail "not installed: $f"
done
config=$(find "$p" -name rfulabConfig.cmake)
[ -n "$config" ] || fail "no rfulabConfig.cmake under $p"
if grep -rqF "$work/first" "$p"; then fail "the install tree names its first prefix: $(grep -rlF "$work/first" "$p")"; fi

# The installed CLI, from the moved tree.
out=$("$p/bin/rfulab" --version)
[ "$out" = "rfulab $version" ] || fail "rfulab --version printed '$out'"
"$p/bin/rfulab" generate "$data/simgen/scenarios/quick_gimbal.yaml" --out "$work/gimbal" > "$work/generate.log"
[ -f "$work/gimbal/manifest.json" ] || fail "generate wrote no manifest"
# Its model came from the moved tree: without the file there, the error names that path.
mv "$data/models/gimbal.xml" "$work/gimbal.xml"
rc=0
"$p/bin/rfulab" generate "$data/simgen/scenarios/quick_gimbal.yaml" --out "$work/none" 2> "$work/err" || rc=$?
mv "$work/gimbal.xml" "$data/models/gimbal.xml"
[ $rc -eq 2 ] || fail "a missing installed model: exit $rc, not 2"
grep -qF "$data/models/gimbal.xml does not exist" "$work/err" || fail "unexpected message: $(cat "$work/err")"
# $RFULAB_DATA_DIR comes first.
rc=0
RFULAB_DATA_DIR=$work/elsewhere "$p/bin/rfulab" generate "$data/simgen/scenarios/quick_gimbal.yaml" \
  --out "$work/none" 2> "$work/err" || rc=$?
[ $rc -eq 2 ] || fail "RFULAB_DATA_DIR without models: exit $rc, not 2"
grep -qF "$work/elsewhere/models/gimbal.xml does not exist" "$work/err" || fail "unexpected message: $(cat "$work/err")"

# A project of its own, against the moved tree.
cmake -S "$here/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$p" \
  -DCMAKE_CXX_COMPILER="$cxx" ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} > "$work/consumer.log" ||
  { cat "$work/consumer.log"; fail "the consumer does not configure"; }
cmake --build "$work/consumer" -j2 >> "$work/consumer.log" || { cat "$work/consumer.log"; fail "the consumer does not build"; }
# Outside <prefix>/bin a program finds the shipped files through RFULAB_DATA_DIR.
RFULAB_DATA_DIR=$data "$work/consumer/consumer" "$work" "$work/gimbal" "$data/simgen/scenarios/quick_gimbal.yaml" \
  > "$work/consumer.out"
cat > "$work/expected.out" <<END
rfulab $version
rotated x: 0.000000 1.000000 0.000000
samples read: 200
estimated tilt: 30.000 deg
error below 1e-6 deg: yes
dataset: model gimbal, 2 trials
model file: $data/models/gimbal.xml
END
diff "$work/expected.out" "$work/consumer.out" || fail "the consumer's output differs from the expected one"
echo "ok: installed, moved, generated from the moved tree, consumer built and ran"
rm -rf "$work"
