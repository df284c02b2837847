#!/bin/sh
# deps.sh - check that the libraries and tools fluid needs are present.
#
# Each library is checked with pkg-config, each tool with `command -v`.
# When something is missing and we run as root with apt-get available, the
# Debian packages are installed (after `apt-get update`); otherwise we stop
# and print the exact `apt-get install` line.  Called by `make deps`, which is
# a prerequisite of the build, `make run` and `make test`.
set -u

# pkg-config module -> Debian package
LIBS="gsl:libgsl-dev libpng:libpng-dev cmocka:libcmocka-dev \
inih:libinih-dev libcjson:libcjson-dev cairo:libcairo2-dev zlib:zlib1g-dev egl:libegl-dev"
# OSMesa is wanted beside EGL where the distribution still ships it (Debian
# 12 does; Mesa 25.1 removed it): required only when apt knows the package.
if ! command -v apt-cache >/dev/null 2>&1 || apt-cache show libosmesa6-dev >/dev/null 2>&1; then
    LIBS="$LIBS osmesa:libosmesa6-dev"
fi
# program -> Debian package
TOOLS="pkg-config:pkg-config ffmpeg:ffmpeg ffprobe:ffmpeg man:man-db"
# plain files -> Debian package (fonts for the HUD and the plots)
FILES="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf:fonts-dejavu-core"

missing=""
add() { case " $missing " in *" $1 "*) ;; *) missing="$missing $1" ;; esac; }

check() {
    missing=""
    for t in $TOOLS; do
        command -v "${t%%:*}" >/dev/null 2>&1 || add "${t#*:}"
    done
    for f in $FILES; do
        [ -e "${f%%:*}" ] || add "${f#*:}"
    done
    if command -v pkg-config >/dev/null 2>&1; then
        for l in $LIBS; do
            pkg-config --exists "${l%%:*}" 2>/dev/null || add "${l#*:}"
        done
    else
        for l in $LIBS; do add "${l#*:}"; done
    fi
}

check
[ -z "$missing" ] && exit 0

echo "fluid: missing packages:$missing" >&2
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "fluid: installing them with apt-get (running as root)" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >&2 || { echo "fluid: apt-get update failed" >&2; exit 1; }
    # shellcheck disable=SC2086
    apt-get install -y -q --no-install-recommends $missing >&2 ||
        { echo "fluid: apt-get install failed" >&2; exit 1; }
    check
    if [ -n "$missing" ]; then
        echo "fluid: still missing after install:$missing" >&2
        exit 1
    fi
    exit 0
fi
echo "fluid: please install them first:" >&2
echo "    sudo apt-get install$missing" >&2
exit 1
