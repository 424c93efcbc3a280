#!/bin/sh
# The acceptance comparison of issue 7: on the synthetic task of this directory, the true
# (noise-free) cost of the best configuration found by `btc irace`, by R irace 3.5 with the
# same scenario and target runner, and by uniform random search (`btc irace --random-search`:
# budget/5 configurations, each on the same 5 instances, best mean wins), over SEEDS seeds
# with the same budget; then each tuner's overhead per experiment.
#
#   ./compare.sh [BUDGET [SEEDS [PARALLEL]]]        (defaults 1000 10 1)
#
# BTC selects the btc binary (default: target/release/btc, else target/debug/btc, else btc on
# PATH); IRACE the R irace command line (default: irace on PATH, else
# /usr/lib/R/site-library/irace/bin/irace). Without R irace its rows are skipped.
#
# Overhead per experiment = wall time of the run / experiments used - the cost of one call of
# the target runner (measured by calling it 200 times from this script), with PARALLEL runs
# at once (use 1 for the overhead). btc also reports its time outside the target runs, and R
# irace is timed once more with an in-process R function as its target runner (no process at
# all), which is R irace's own overhead.
set -eu
cd "$(dirname "$0")"
BUDGET=${1:-1000}
SEEDS=${2:-10}
PARALLEL=${3:-1}
root=../..
if [ -z "${BTC:-}" ]; then
    if [ -x $root/target/release/btc ]; then BTC=$root/target/release/btc
    elif [ -x $root/target/debug/btc ]; then BTC=$root/target/debug/btc
    else BTC=btc; fi
fi
if [ -z "${IRACE:-}" ]; then
    if command -v irace >/dev/null 2>&1; then IRACE=irace
    elif [ -x /usr/lib/R/site-library/irace/bin/irace ]; then IRACE=/usr/lib/R/site-library/irace/bin/irace
    else IRACE=; fi
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
now() { date +%s.%N; }

# The first command line after "# Best configurations as commandlines", without its ID.
best() { sed -n '/^# Best configurations as commandlines/{n;p;q;}' "$1" | sed 's/^[0-9]* *//'; }
used() { sed -n 's/^# experimentsUsedSoFar: *//p' "$1" | tail -n 1; }

# Cost of one target-runner call.
t0=$(now)
i=0
while [ $i -lt 200 ]; do
    ./target-runner 1 1 $((i + 1)) inst-001 --algo b --n 42 --x -2 --y 3 >/dev/null
    i=$((i + 1))
done
t1=$(now)
runner_ms=$(echo "$t0 $t1" | awk '{ printf "%.3f", ($2 - $1) * 1000 / 200 }')
echo "# budget $BUDGET, $SEEDS seeds, $PARALLEL target runs at once; one target-runner call: $runner_ms ms"

printf '%-6s %-14s %-12s %-48s %s\n' seed method true_cost best wall_s >"$tmp/table"
for s in $(seq 1 "$SEEDS"); do
    for method in btc random R; do
        out=$tmp/$method-$s.txt
        t0=$(now)
        case $method in
            btc) "$BTC" irace --scenario scenario.txt --seed "$s" --max-experiments "$BUDGET" \
                     --parallel "$PARALLEL" >"$out" ;;
            random) "$BTC" irace --scenario scenario.txt --seed "$s" --max-experiments "$BUDGET" \
                     --parallel "$PARALLEL" --random-search >"$out" ;;
            R) [ -n "$IRACE" ] || continue
               mkdir -p "$tmp/exec"
               "$IRACE" --scenario scenario.txt --seed "$s" --max-experiments "$BUDGET" \
                   --parallel "$PARALLEL" --exec-dir "$tmp/exec" >"$out" 2>&1 ;;
        esac
        t1=$(now)
        cfg=$(best "$out")
        if [ -z "$cfg" ]; then echo "no result from $method, seed $s:" >&2; tail "$out" >&2; exit 1; fi
        # shellcheck disable=SC2086
        tc=$(./target-runner --true-cost $cfg)
        u=$(used "$out")
        [ "$method" = random ] && u=$BUDGET
        wall=$(echo "$t0 $t1" | awk '{ printf "%.2f", $2 - $1 }')
        printf '%-6s %-14s %-12s %-48s %s %s\n' "$s" "$method" "$tc" "$(echo $cfg | tr ' ' '_')" "$wall" "$u" >>"$tmp/table"
        inside=$(sed -n 's/.*outside the target runs: [0-9.]* s (\([0-9.]*\) µs per experiment).*/\1/p' "$out")
        [ -n "$inside" ] && echo "$method $inside" >>"$tmp/inside"
    done
done
cat "$tmp/table"
echo
echo "method          mean ± sd of the true cost   runs   wall/experiment - runner call"
awk -v r="$runner_ms" 'NR > 1 {
        n[$2]++; s[$2] += $3; q[$2] += $3 * $3; w[$2] += $5; e[$2] += $6 }
    END {
        split("btc R random", order, " ")
        name["btc"] = "btc irace"; name["R"] = "R irace 3.5"; name["random"] = "random search"
        for (k = 1; k <= 3; k++) {
            m = order[k]; if (!(m in n)) continue
            mean = s[m] / n[m]; sd = n[m] > 1 ? sqrt((q[m] - n[m] * mean * mean) / (n[m] - 1)) : 0
            printf "%-15s %.4f ± %.4f              %4d   %.3f ms\n", name[m], mean, sd, n[m], w[m] * 1000 / e[m] - r
        }
    }' "$tmp/table"
if [ -f "$tmp/inside" ]; then
    awk '$1 == "btc" { s += $2; n++ } END { if (n) printf "btc irace, time outside the target runs: %.1f µs per experiment\n", s / n }' "$tmp/inside"
fi

# R irace's own overhead: the same task with an in-process R function as the target runner.
if [ -n "$IRACE" ] && command -v Rscript >/dev/null 2>&1; then
    cat >"$tmp/inproc.R" <<'EOF'
suppressMessages(library(irace))
args <- commandArgs(TRUE)
budget <- as.integer(args[1]); nseeds <- as.integer(args[2])
params <- readParameters("parameters.txt")
u <- function(k) { v <- sin(k * 12.9898) * 43758.5453; 2 * (v - floor(v)) - 1 }
f <- function(p) {
  it <- ((p$n - 42) / 20)^2
  if (p$algo == "a") 1 + (p$x - 1)^2 + it
  else if (p$algo == "b") (p$x + 2)^2 + 0.5 * (p$y - 3)^2 + it
  else 2 + 0.5 * p$x^2 + it
}
runner <- function(experiment, scenario) {
  p <- experiment$configuration
  p <- list(algo = p$algo, n = as.numeric(p$n), x = as.numeric(p$x), y = as.numeric(p$y))
  i <- as.numeric(sub("^.*[^0-9]", "", experiment$instance))
  list(cost = f(p) * (1 + 0.2 * u(i)) + 0.5 * u(i) + 0.5 * u(experiment$seed + 7919 * i), call = "")
}
instances <- sprintf("inst-%03d", 1:50)
used <- 0; t0 <- proc.time()[["elapsed"]]; tot <- 0
for (s in seq_len(nseeds)) {
  sc <- checkScenario(defaultScenario(list(targetRunner = runner, maxExperiments = budget,
        instances = instances, seed = s, quiet = TRUE, logFile = "", parameterFile = "",
        execDir = tempdir())))
  b <- irace(scenario = sc, parameters = params)[1, ]
  tot <- tot + f(list(algo = b$algo, n = as.numeric(b$n), x = as.numeric(b$x), y = as.numeric(b$y)))
  used <- used + budget
}
dt <- proc.time()[["elapsed"]] - t0
cat(sprintf("R irace with an in-process R target runner: %.3f ms per experiment (mean true cost %.4f over %d seeds)\n",
            dt * 1000 / used, tot / nseeds, nseeds))
EOF
    Rscript "$tmp/inproc.R" "$BUDGET" 3
fi
