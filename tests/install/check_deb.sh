#!/usr/bin/env bash
# install.deb: `cpack -G DEB` of this build writes rfulab_<version>_<arch>.deb with the CLI, the libraries,
# the CMake package and the shipped files under /usr, and Depends worked out from bin/rfulab's libraries.
# usage: check_deb.sh <build dir> <work dir> <version>
set -euo pipefail
build=$1 work=$2 version=$3
fail() {
  echo "FAIL: $*"
  exit 1
}
rm -rf "$work"
mkdir -p "$work"
cpack --config "$build/CPackConfig.cmake" -G DEB -B "$work" > "$work/cpack.log" || { cat "$work/cpack.log"; fail "cpack"; }
deb=$(find "$work" -maxdepth 1 -name "rfulab_${version}_*.deb")
[ -n "$deb" ] || fail "no rfulab_${version}_*.deb in $work"
[ "$(dpkg-deb -f "$deb" Package)" = rfulab ] || fail "Package: $(dpkg-deb -f "$deb" Package)"
[ "$(dpkg-deb -f "$deb" Version)" = "$version" ] || fail "Version: $(dpkg-deb -f "$deb" Version)"
[ -n "$(dpkg-deb -f "$deb" Maintainer)" ] || fail "no Maintainer"
depends=$(dpkg-deb -f "$deb" Depends)
for d in libmujoco libyaml-cpp libfmt libhdf5 libstdc++6 python3; do
  [[ $depends == *"$d"* ]] || fail "Depends lacks $d: $depends"
done
dpkg-deb -c "$deb" | awk '{print $NF}' > "$work/files"
for f in ./usr/bin/rfulab ./usr/include/rfu/quat.h ./usr/include/rfulab/resources.h \
         ./usr/share/rfulab/models/gimbal.xml ./usr/share/rfulab/simgen/scenarios/quick_gimbal.yaml \
         ./usr/share/rfulab/eval/plots/sweep.py ./usr/share/doc/rfulab/LICENSE; do
  grep -qxF "$f" "$work/files" || fail "not in the package: $f"
done
grep -qE '^\./usr/lib/(x86_64-linux-gnu/)?cmake/rfulab/rfulabConfig\.cmake$' "$work/files" || fail "no rfulabConfig.cmake"
grep -qE '^\./usr/lib/(x86_64-linux-gnu/)?librfu\.a$' "$work/files" || fail "no librfu.a"
echo "ok: $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB, $(wc -l < "$work/files") entries; Depends: $depends"
rm -rf "$work"
