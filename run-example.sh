#!/usr/bin/env bash
# Set up btc and run its main job on a built-in example:
#   1. build btc (release);
#   2. check, lint and simulate the paper's MARKER AGGREGATION reference design;
#   3. design a tree for the mission with irace on a small budget (2 000 simulation runs);
#   4. draw the designed tree and write a browser replay of one of its runs.
# Everything lands in ./example-output/.
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v cargo >/dev/null 2>&1; then
    echo "error: btc needs a Rust toolchain (cargo); see https://rustup.rs" >&2
    exit 1
fi
# Chromium is only needed by the replay's browser test (`cargo test`), not by this example:
# say so, and install it only when asked to (BTC_INSTALL_CHROMIUM=1, as root with apt-get).
if ! command -v chromium >/dev/null 2>&1; then
    if [ "${BTC_INSTALL_CHROMIUM:-0}" = 1 ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "== installing Debian's chromium for the browser test (apt-get install chromium)"
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null \
            || echo "note: could not install chromium; cargo test will list the browser test as ignored" >&2
    else
        echo "note: chromium is not installed, so \`cargo test\` will list the replay's browser test" \
            "as ignored; install it with \`apt-get install chromium\`, or rerun this script as root" \
            "with BTC_INSTALL_CHROMIUM=1" >&2
    fi
fi
echo "== build btc (release; the first build takes about 10 minutes on 2 cores)"
cargo build --release
btc=./target/release/btc
out=example-output
mkdir -p "$out"

echo "== check and lint examples/marker-aggregation.bt"
$btc check examples/marker-aggregation.bt
$btc lint examples/marker-aggregation.bt

echo "== simulate it on 10 seeds"
$btc simulate examples/marker-aggregation.bt --mission marker-aggregation --runs 10

echo "== design a tree with irace (budget: 2000 simulation runs, a tiny one so that it ends in"
echo "   minutes; expect a tree far below the reference design, which the paper's budgets of"
echo "   20 000 to 200 000 runs approach)"
$btc design --method irace --mission marker-aggregation --budget 2000 --seed 1 \
    --out "$out/best.bt" --log "$out/run.json" --no-checkpoint

echo "== pictures"
$btc render "$out/best.bt" -o "$out/best.svg"
$btc simulate "$out/best.bt" --mission marker-aggregation --seed 1 --replay "$out/replay.html"
$btc report "$out/run.json" -o "$out/convergence.svg"
echo "wrote $out/best.bt, $out/best.svg, $out/replay.html (open it in a browser; add #play to"
echo "its address to start playing, #t=1500 to open at tick 1500), $out/convergence.svg"
echo "btc is at ./target/release/btc; \`cargo install --path .\` puts it on your PATH as btc"
