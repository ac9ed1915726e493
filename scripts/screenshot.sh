#!/usr/bin/env bash
# Starts the real editor under Xvfb (software Vulkan: Mesa's lavapipe) and saves a screenshot of
# it to target/screenshot.png. Needs xvfb, imagemagick, mesa-vulkan-drivers, libvulkan1.
# Usage: scripts/screenshot.sh [release|debug|test]  (default: debug; test = the test profile, whose
# libraries `cargo test` has already built)
# SCREENSHOT_PROJECT=samples/rock_lump.json opens that project instead of the embedded rock sample;
# SCREENSHOT_WAIT=seconds (default 12) is how long the editor runs before the picture.
set -euo pipefail
cd "$(dirname "$0")/.."
profile="${1:-debug}"
case "$profile" in
    release) cargo build --release --workspace --bin grotto-editor; dir=release ;;
    test) cargo build --profile test --workspace --bin grotto-editor; dir=debug ;;
    *) cargo build --workspace --bin grotto-editor; dir=debug ;;
esac
bin="target/$dir/grotto-editor"
runtime_dir="$(mktemp -d)"
chmod 700 "$runtime_dir"
export XDG_RUNTIME_DIR="$runtime_dir"
# A private storage folder, so no recovery file or recent list of the user's leaks in.
export HOME="$runtime_dir"
display=":$((90 + RANDOM % 100))"
Xvfb "$display" -screen 0 1280x800x24 -nolisten tcp &
xvfb_pid=$!
cleanup() {
    [ -n "${app_pid:-}" ] && kill "$app_pid" 2>/dev/null || true
    kill "$xvfb_pid" 2>/dev/null || true
    rm -rf "$runtime_dir"
}
trap cleanup EXIT
sleep 2
DISPLAY="$display" "$bin" ${SCREENSHOT_PROJECT:+"$SCREENSHOT_PROJECT"} &
app_pid=$!
# The first frame, then the worker's thumbnails.
sleep "${SCREENSHOT_WAIT:-12}"
if ! kill -0 "$app_pid" 2>/dev/null; then
    echo "the editor exited before the screenshot" >&2
    exit 1
fi
mkdir -p target
DISPLAY="$display" import -window root target/screenshot.png
echo "wrote target/screenshot.png"
