#!/usr/bin/env bash
# The Debian package from a user's side, without touching the machine: CPack builds the .deb
# from this build tree, dpkg-deb -x unpacks it into a temporary root, and from there the
# installed limber runs a shipped diagram (the same CSV as the build tree's limber), the
# example plugin builds against the unpacked SDK with find_package(limber) and runs, a program
# builds against the unpacked library through pkg-config, and the man pages and the completion
# are where man and bash-completion look (docs/install.md "Packaging").
# Run by ctest as: bash cli_package.sh path-to-limber source-dir
set -u
limber=$1
src=$2
build=$(cd "$(dirname "$limber")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
step() { echo "cli_package: $*"; }
die() { echo "FAIL: $*"; exit 1; }
for tool in cpack dpkg-deb pkg-config; do
    command -v $tool >/dev/null || die "$tool is not installed (tools/bootstrap installs it)"
done

step "cpack -G DEB"
(cd "$tmp" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/pkg") >"$tmp/cpack.log" 2>&1 ||
    { cat "$tmp/cpack.log"; die "cpack"; }
deb=$(ls "$tmp"/pkg/limber_*.deb 2>/dev/null | head -n 1)
[ -n "$deb" ] || { cat "$tmp/cpack.log"; die "cpack made no limber_*.deb"; }
info=$(dpkg-deb -f "$deb" Package Version Depends) || die "dpkg-deb -f"
echo "$info" | grep -qx "Package: limber" || die "the package is not named limber: $info"
echo "$info" | grep -q "^Depends:.*libsundials" || die "the package does not depend on SUNDIALS: $info"

step "dpkg-deb -x into a temporary root"
root=$tmp/root
dpkg-deb -x "$deb" "$root" || die "dpkg-deb -x"
usr=$root/usr
for f in bin/limber lib/liblimber.so lib/liblimber.a include/limber/limber.h include/limber/block.h \
    lib/cmake/limber/limberConfig.cmake lib/pkgconfig/limber.pc share/man/man1/limber.1 \
    share/man/man1/limber-run.1 share/man/man1/limber-lti-bode.1 \
    share/bash-completion/completions/limber share/limber/diagrams/pitch_loop.xml \
    share/limber/examples/plugin/CMakeLists.txt share/limber/schemas/limber.xsd \
    share/limber/schemas/limber.schema.json share/doc/limber/README.md; do
    [ -e "$usr/$f" ] || die "not in the package: /usr/$f"
done

step "limber run a shipped diagram from the unpacked root"
export LD_LIBRARY_PATH="$usr/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
"$usr/bin/limber" run "$usr/share/limber/diagrams/pitch_loop.xml" -o "$tmp/pkg.csv" ||
    die "the packaged limber run failed"
"$limber" run "$src/diagrams/pitch_loop.xml" -o "$tmp/tree.csv" || die "the build's limber run failed"
cmp -s "$tmp/pkg.csv" "$tmp/tree.csv" || die "the packaged limber wrote another CSV than the build's"
[ "$(wc -l <"$tmp/pkg.csv")" -gt 100 ] || die "the packaged run wrote $(wc -l <"$tmp/pkg.csv") lines"
"$usr/bin/limber" --version | grep -q '^limber ' || die "limber --version"

step "the example plugin against the unpacked SDK (find_package(limber))"
cp -r "$usr/share/limber/examples/plugin" "$tmp/plugin"
cmake -S "$tmp/plugin" -B "$tmp/plugin/build" -DCMAKE_PREFIX_PATH="$usr" -DCMAKE_BUILD_TYPE=Release \
    >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; die "configure the example plugin"; }
grep -q "$root" "$tmp/plugin/build/CMakeCache.txt" || die "the example did not find the unpacked limber"
cmake --build "$tmp/plugin/build" >"$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; die "build the example plugin"; }
ctest --test-dir "$tmp/plugin/build" --output-on-failure >"$tmp/ctest.log" 2>&1 ||
    { cat "$tmp/ctest.log"; die "the example plugin's tests"; }
LIMBER_PLUGIN_PATH="$tmp/plugin/build" "$usr/bin/limber" run "$usr/share/limber/examples/plugin/flex_modes.xml" \
    -o "$tmp/q.csv" || die "limber run with the example plugin"
[ "$(head -n 1 "$tmp/q.csv")" = "time,q[1],q[2]" ] || die "the plugin's run wrote $(head -n 1 "$tmp/q.csv")"

step "a program against the unpacked library (pkg-config)"
cat >"$tmp/host.c" <<'C'
#include <stdio.h>
#include <limber/limber.h>
int main(void)
{
    lb_context *ctx = lb_context_create(NULL);
    if (!ctx) {
        return 1;
    }
    printf("%s\n", LB_VERSION_STRING);
    lb_context_destroy(ctx);
    return 0;
}
C
san=$(sed -n 's/^CMAKE_C_FLAGS:STRING=//p' "$build/CMakeCache.txt" | grep -o -- '-fsanitize=[^ ]*' | head -n 1)
flags=$(PKG_CONFIG_PATH="$usr/lib/pkgconfig" pkg-config --cflags --libs limber) || die "pkg-config limber"
# The .pc file finds its prefix from its own folder (relocatable): -I$usr/lib/pkgconfig/../../include.
inc=$(PKG_CONFIG_PATH="$usr/lib/pkgconfig" pkg-config --variable=includedir limber)
[ "$(cd "$inc" && pwd)" = "$usr/include" ] || die "pkg-config points elsewhere: $flags"
# shellcheck disable=SC2086
cc -std=c11 $san -o "$tmp/host" "$tmp/host.c" $flags || die "compiling against the unpacked library"
ldd "$tmp/host" | grep -q "$usr/lib/liblimber.so" || die "the program does not load the unpacked liblimber.so"
[ "$("$tmp/host")" = "$("$usr/bin/limber" --version | cut -d' ' -f2)" ] || die "the program's version"

step "man pages and completion"
if command -v groff >/dev/null; then
    groff -man -Tascii -P-cbou "$usr/share/man/man1/limber-run.1" 2>/dev/null | grep -q -- '--stop-time T' ||
        die "limber-run.1 does not list --stop-time T"
fi
bash -n "$usr/share/bash-completion/completions/limber" || die "the completion is not valid bash"
step ok
