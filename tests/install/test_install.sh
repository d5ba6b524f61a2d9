#!/bin/sh
# alvis install test: `make _install` into a staged prefix under the build folder, check what
# it installed and what each library and program links, and build two tiny programs out of
# tree with nothing but the staged pkg-config files:
#   - embed.c (C and C++) on libalvis alone (`pkg-config alvis`, plus its own -lEGL): its own
#     raw-EGL context, a scene built by hand, one frame into its own FBO checked against
#     Lambert's formula, and bad descs that create must refuse;
#   - hello.c (C and C++) on libalvis-platform (`pkg-config alvis-platform`): import, an alvis
#     context, one frame checked the same way.
# Prints "N passed, N failed[, N skipped]". Build folder: $ALVIS_BUILD (default build).
build=${ALVIS_BUILD:-build}
root=$(pwd)
stage="$root/$build/stage"
work="$root/$build/tests/install"
pass=0; fail=0; skip=0
ok() { echo "ok   $1"; pass=$((pass+1)); }
bad() { echo "FAIL $1"; fail=$((fail+1)); }
check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
# NEEDED entries of an ELF file, one per line
needed() { readelf -d "$1" 2>/dev/null | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'; }
# the words of $1 that are not among the words of $2 (empty: nothing extra)
extra() { for w in $1; do case " $2 " in *" $w "*) ;; *) printf '%s ' "$w";; esac; done; }

rm -rf "$stage" "$work"; mkdir -p "$work"
if make --no-print-directory -s _install BUILD="$build" PREFIX="$stage" >"$work/install.log" 2>&1; then
  ok "make _install PREFIX=$stage"
else
  cat "$work/install.log"; bad "make _install"
fi
for f in lib/libalvis.a lib/libalvis.so lib/libalvis.so.0 lib/libalvis-platform.a \
         lib/pkgconfig/alvis.pc lib/pkgconfig/alvis-platform.pc include/alvis/alvis.h \
         include/alvis/alvis_base.h include/alvis/alvis_render.h include/alvis/alvis_context.h \
         include/alvis/alvis_io.h include/alvis/alvis_video.h bin/alvis bin/alvis-play \
         share/man/man1/alvis.1 share/man/man1/alvis-play.1; do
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

# What links what (issue 16): libalvis needs the GLES entry points, libm and pthread only; no
# program has OSMesa in NEEDED (context.c dlopens it for --backend osmesa only).
export PKG_CONFIG_PATH="$stage/lib/pkgconfig"
check "pkg-config finds alvis in the stage" "[ \"\$(pkg-config --variable=prefix alvis)\" = '$stage' ]"
for mode in "" --static; do
  libs=$(pkg-config $mode --libs alvis | tr ' ' '\n' | grep -v "^-L$stage/lib\$" | tr '\n' ' ')
  x=$(extra "$libs" "-lalvis -lGLESv2 -lm -lpthread")
  check "pkg-config $mode --libs alvis is -lalvis -lGLESv2 -lm -lpthread${x:+ (extra: $x)}" "[ -z '$x' ] && [ -z \"\$(extra '-lalvis -lGLESv2' '$libs')\" ]"
done
plibs=$(pkg-config --libs alvis-platform)
check "pkg-config --libs alvis-platform: -lalvis-platform before -lalvis, no OSMesa ($plibs)" \
  "echo ' $plibs ' | grep -q -- ' -lalvis-platform .* -lalvis ' && ! echo '$plibs' | grep -qi osmesa"
so=$(readelf -d "$stage/lib/libalvis.so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
check "libalvis.so has soname libalvis.so.0 ($so)" "[ '$so' = libalvis.so.0 ]"
n=$(needed "$stage/lib/libalvis.so" | tr '\n' ' ')
x=$(extra "$n" "libGLESv2.so.2 libm.so.6 libc.so.6 libpthread.so.0")
check "libalvis.so NEEDED only libGLESv2/libm/libc/libpthread ($n)" "[ -z '$x' ] && echo '$n' | grep -q libGLESv2"
x=$(nm -D --defined-only "$stage/lib/libalvis.so" | awk '{print $3}' | grep -v '^alvis_' ; \
    nm -D --defined-only "$stage/lib/libalvis.so" | awk '$3 ~ /__/ {print $3}')
check "libalvis.so exports the public alvis_* only${x:+ (also: $(echo $x))}" "[ -z '$x' ]"
# the archive too (a SAN build links the .so without --no-undefined): nothing from the platform
x=$(nm -u "$stage/lib/libalvis.a" | awk '{print $2}' | grep -E '^(egl|OSMesa|ai[A-Z]|av|sws_|swr_|rtc|cJSON|png_|SDL_)' | sort -u | tr '\n' ' ')
check "libalvis.a references no EGL, OSMesa, assimp, libav, Embree, cJSON, PNG or SDL symbol${x:+ ($x)}" "[ -z '$x' ]"
x=""; n=0
for p in "$stage/bin/alvis" "$stage/bin/alvis-play" $(find "$build/tests" "$build/data" -type f -perm -u+x 2>/dev/null); do
  case $p in *.sh|*.d) continue;; esac
  readelf -h "$p" >/dev/null 2>&1 || continue
  n=$((n+1))
  needed "$p" | grep -qi osmesa && x="$x ${p#$root/}"
done
check "no program has OSMesa in NEEDED ($n programs: alvis, alvis-play, tests, data tools)${x:+ (has it:$x)}" "[ -z '$x' ] && [ $n -ge 3 ]"
# where the installed alvis's GL calls bind at run time (glibc's loader says): libGLESv2, never
# an OSMesa linked ahead of it (which used to capture them, EGL backend included)
b=$(LD_DEBUG=bindings "$stage/bin/alvis" render data/scenes/quad_light.gltf --size 32x18 --out "$work/egl.pfm" 2>&1 |
    sed -n "s|.*binding file [^ ]*/bin/alvis \[0\] to \([^ ]*\) \[0\]: normal symbol \`glDrawArrays'.*|\1|p")
if [ -z "$b" ]; then echo "SKIP GL binding check: no LD_DEBUG=bindings output"; skip=$((skip+1))
else check "installed alvis binds glDrawArrays to libGLESv2 ($b)" "echo '$b' | grep -q 'libGLESv2\.so'"; fi
out=$("$stage/bin/alvis" render data/scenes/quad_light.gltf --size 32x18 --backend osmesa --stats --out "$work/osmesa.pfm" 2>&1); rc=$?
check "installed alvis renders with --backend osmesa (dlopened): exit $rc" "[ $rc -eq 0 ] && [ -s '$work/osmesa.pfm' ] && echo '$out' | grep -q '^alvis render: OSMesa: 4'"

aflags=$(pkg-config --cflags --libs alvis)
pflags=$(pkg-config --cflags --libs alvis-platform)
egl=$(pkg-config --libs egl)
for f in embed hello; do cp "tests/install/$f.c" "$work/$f.c"; cp "tests/install/$f.c" "$work/$f.cpp"; done
cd "$work" || exit 1
export LD_LIBRARY_PATH="$stage/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
# out of tree: only the staged install's flags, never the source tree's include folders.
# embed_static links libalvis.a in place of -lalvis (what a static embedder gets).
sflags=$(echo " $aflags " | sed "s| -lalvis | $stage/lib/libalvis.a |")
build_one() { # name compiler source flags...
  n=$1; shift
  if "$@" -o "$n" 2>"$n.log"; then ok "$n builds against the stage"; else cat "$n.log"; bad "$n builds against the stage"; fi
}
build_one embed_c cc -std=c99 -Wall -Wextra -Werror -Wpedantic embed.c $aflags $egl
build_one embed_cpp c++ -Wall -Wextra -Werror embed.cpp $aflags $egl
build_one embed_static cc -std=c99 -Wall -Wextra -Werror embed.c $sflags $egl
build_one hello_c cc -std=c99 -Wall -Wextra -Werror hello.c $pflags
build_one hello_cpp c++ -Wall -Wextra -Werror hello.cpp $pflags
n=$(needed embed_c | tr '\n' ' ')
x=$(extra "$n" "libalvis.so.0 libGLESv2.so.2 libEGL.so.1 libm.so.6 libc.so.6 libpthread.so.0")
check "embed_c NEEDED: libalvis.so.0, GLES, EGL, libm, libc only ($n)" "[ -z '$x' ] && echo '$n' | grep -q libalvis.so.0"
check "embed_static does not need libalvis.so" "[ -x embed_static ] && ! needed embed_static | grep -q libalvis"

# embed's two "desc-" lines (issue 16 section 3, desc validation at create): each bad desc must
# be refused with ALVIS_E_ARGUMENT, no renderer, and a last error naming the field.
for p in embed_c embed_cpp embed_static hello_c hello_cpp; do
  [ -x "$p" ] || { bad "$p renders a lit frame (not built)"; continue; }
  case $p in hello_*) out=$("./$p" "$root/data/scenes/quad_light.gltf" 2>&1);; *) out=$("./$p" 2>&1);; esac
  rc=$?
  echo "$out" | grep -v '^desc-'
  if [ $rc -eq 77 ] && { [ "${CI:-}" = true ] || [ "${ALVIS_REQUIRE_GL:-0}" = 1 ]; }; then
    bad "$p: no GL context (required: CI=true or ALVIS_REQUIRE_GL=1)"; continue
  fi
  if [ $rc -eq 77 ]; then echo "SKIP $p: no GL context"; skip=$((skip+1)); continue; fi
  case $p in
    hello_*) check "$p renders the quad light's floor within 10% of Lambert's formula" "[ $rc -eq 0 ]";;
    *) check "$p renders its hand-made scene (floor within 10% of Lambert, background black)" "[ $rc -eq 0 ]"
       [ $p = embed_c ] || continue
       for d in "tile_w 9" "RATIO|NO_RATIO"; do
         line=$(echo "$out" | grep -F "desc-ok $d:")
         if [ -n "$line" ]; then ok "create refuses bad desc ${line#desc-ok } with no renderer"
         else bad "create refuses bad desc $d: $(echo "$out" | grep -F "desc-fail $d")"; fi
       done;;
  esac
done
if [ $skip -gt 0 ]; then echo "$pass passed, $fail failed, $skip skipped"; else echo "$pass passed, $fail failed"; fi
[ $fail -eq 0 ]
