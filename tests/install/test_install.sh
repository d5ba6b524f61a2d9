#!/bin/sh
# alvis install test: `make _install` into a staged prefix under the build folder, check what
# it installed, and build a tiny program out of tree (as C and as C++) with nothing but
# `pkg-config --cflags --libs alvis`; it renders one frame and checks it is lit correctly.
# Prints "N passed, N failed[, N skipped]". Build folder: $ALVIS_BUILD (default build).
build=${ALVIS_BUILD:-build}
root=$(pwd)
stage="$root/$build/stage"
work="$root/$build/tests/install"
pass=0; fail=0; skip=0
ok() { echo "ok   $1"; pass=$((pass+1)); }
bad() { echo "FAIL $1"; fail=$((fail+1)); }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }

rm -rf "$stage" "$work"; mkdir -p "$work"
if make --no-print-directory -s _install BUILD="$build" PREFIX="$stage" >"$work/install.log" 2>&1; then
  ok "make _install PREFIX=$stage"
else
  cat "$work/install.log"; bad "make _install"
fi
for f in lib/libalvis.a lib/pkgconfig/alvis.pc include/alvis/alvis.h include/alvis/alvis_base.h \
         include/alvis/alvis_render.h include/alvis/alvis_context.h include/alvis/alvis_io.h \
         include/alvis/alvis_video.h bin/alvis bin/alvis-play share/man/man1/alvis.1 \
         share/man/man1/alvis-play.1; do
  check "installed $f" "[ -s '$stage/$f' ]"
done
check "internal headers not installed" "[ ! -e '$stage/include/alvis/gl_util.h' ] && [ ! -e '$stage/include/alvis/renderer_internal.h' ] && [ ! -e '$stage/include/alvis/alvis_cmd.h' ]"
check "installed binaries run (--help exit 0)" "'$stage/bin/alvis' --help >/dev/null && '$stage/bin/alvis-play' --help >/dev/null"
check "man pages format without warnings" "[ -z \"\$(groff -man -Tutf8 -ww -z '$stage/share/man/man1/alvis.1' '$stage/share/man/man1/alvis-play.1' 2>&1)\" ]"

# every option the programs' --help lists is in the man page (and every command has a section)
manopts() { sed 's/\\-/-/g' "$1" | grep -o -e '--[a-z][a-z-]*' | sort -u; }
helpopts() { "$@" --help 2>&1 | grep -o -e '--[a-z][a-z-]*' | sort -u; }
missing=$(helpopts "$build/alvis-play" | while read -r o; do manopts doc/alvis-play.1 | grep -qx -e "$o" || echo "$o"; done)
check "alvis-play --help options all in alvis-play.1 ${missing:+(missing: $missing)}" "[ -z '$missing' ]"
cmds=$("$build/alvis" --help | sed -n 's/^  \([a-z][a-z]*\) .*/\1/p')
missing=""
for c in $cmds; do
  grep -q "^\.SS $c " doc/alvis.1 || missing="$missing $c"
  for o in $(helpopts "$build/alvis" "$c"); do manopts doc/alvis.1 | grep -qx -e "$o" || missing="$missing $c:$o"; done
done
check "alvis commands and their --help options all in alvis.1 ${missing:+(missing:$missing)}" "[ -z '$missing' ]"

export PKG_CONFIG_PATH="$stage/lib/pkgconfig"
check "pkg-config finds alvis in the stage" "[ \"\$(pkg-config --variable=prefix alvis)\" = '$stage' ]"
flags=$(pkg-config --cflags --libs alvis)
cp tests/install/hello.c "$work/hello.c"; cp tests/install/hello.c "$work/hello.cpp"
cd "$work" || exit 1
# out of tree: only the staged install's flags, never the source tree's include folders
if cc -std=c99 -Wall -Wextra -Werror -o hello_c hello.c $flags 2>cc.log; then ok "C build with pkg-config"; else cat cc.log; bad "C build with pkg-config"; fi
if c++ -Wall -Wextra -Werror -o hello_cpp hello.cpp $flags 2>cxx.log; then ok "C++ build with pkg-config"; else cat cxx.log; bad "C++ build with pkg-config"; fi
for p in hello_c hello_cpp; do
  [ -x "$p" ] || { bad "$p renders a lit frame (not built)"; continue; }
  out=$("./$p" "$root/data/scenes/quad_light.gltf" 2>&1); rc=$?
  echo "$out"
  if [ $rc -eq 77 ] && { [ "${CI:-}" = true ] || [ "${ALVIS_REQUIRE_GL:-0}" = 1 ]; }; then
    bad "$p: no GL context (required: CI=true or ALVIS_REQUIRE_GL=1)"
  elif [ $rc -eq 77 ]; then echo "SKIP $p: no GL context"; skip=$((skip+1));
  elif [ $rc -eq 0 ]; then ok "$p renders the quad light's floor within 10% of Lambert's formula"
  else bad "$p renders a lit frame (exit $rc)"; fi
done
if [ $skip -gt 0 ]; then echo "$pass passed, $fail failed, $skip skipped"; else echo "$pass passed, $fail failed"; fi
[ $fail -eq 0 ]
