#!/usr/bin/env bash
# Runs one cargo-fuzz target for SECONDS seconds (one job) on its corpus
# (fuzz/corpus/TARGET, kept between runs) and its seeds (fuzz/seeds/TARGET;
# for `scenario` also examples/*.toml), then prints the number of executions
# from libFuzzer's final statistics. Exits non-zero when libFuzzer found an
# input that panics, crashes, leaks, runs out of memory or times out (it is
# written to fuzz/artifacts/TARGET/).
#
#   fuzz/run.sh scenario 60
#   FUZZ_ARGS="-seed=1" fuzz/run.sh c_api 600   # extra libFuzzer options
#
# Targets: scenario, gmsh, mfront_metadata, c_api. Built with
# `cargo fuzz build -a` (release, debug assertions and overflow checks on,
# AddressSanitizer) on the nightly toolchain, or on the only toolchain with
# RUSTC_BOOTSTRAP=1. Reproduce a finding with the same flags, e.g.
# `cargo +nightly fuzz run -a c_api fuzz/artifacts/c_api/crash-…`.
set -euo pipefail

if [ $# -ne 2 ] || ! [[ $2 =~ ^[0-9]+$ ]]; then
  echo "usage: $0 TARGET SECONDS" >&2
  exit 2
fi
target=$1
seconds=$2
fuzz=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$fuzz")
cd "$root"

# Release builds with debug assertions, overflow checks and AddressSanitizer
# (FUZZ_SANITIZER=none for a faster run without it, in its own target dir).
flags=(-a)
if [ "${FUZZ_SANITIZER:-address}" != address ]; then
  flags+=(-s "$FUZZ_SANITIZER" --target-dir "$fuzz/target/$FUZZ_SANITIZER")
fi
case $target in
  scenario) max_len=16384 ;;
  gmsh) max_len=4096 ;;
  mfront_metadata) max_len=8192 ;;
  c_api) max_len=2048 ;;
  *)
    echo "run.sh: unknown target \`$target\` (scenario, gmsh, mfront_metadata, c_api)" >&2
    exit 2
    ;;
esac

# cargo fuzz needs a nightly compiler: the nightly toolchain where rustup has
# one, else the installed compiler with its nightly features unlocked
# (RUSTC_BOOTSTRAP=1; a machine may have a single toolchain).
if cargo +nightly --version >/dev/null 2>&1; then
  cargo=(cargo +nightly)
else
  export RUSTC_BOOTSTRAP=1
  cargo=(cargo)
fi

corpus=$fuzz/corpus/$target
mkdir -p "$corpus" "$fuzz/artifacts/$target"
seeds=()
[ -d "$fuzz/seeds/$target" ] && seeds+=("$fuzz/seeds/$target")
if [ "$target" = scenario ]; then
  # The examples, as they are in the repository.
  mkdir -p "$fuzz/corpus/scenario-examples"
  cp examples/*.toml "$fuzz/corpus/scenario-examples/"
  seeds+=("$fuzz/corpus/scenario-examples")
fi

if [ -z "${NSPFEM_OGS_LIB:-}" ] && [ -f "$root/.cache/ogs/libOgsMFrontBehaviour.so" ]; then
  export NSPFEM_OGS_LIB="$root/.cache/ogs/libOgsMFrontBehaviour.so"
fi

# The mfront_metadata seeds are snapshots of the ogs library's metadata,
# written here (not committed); without the library the target starts from
# an empty corpus.
if [ "$target" = mfront_metadata ] && ! compgen -G "$fuzz/seeds/mfront_metadata/*.bin" >/dev/null; then
  if [ -n "${NSPFEM_OGS_LIB:-}" ]; then
    "${cargo[@]}" run --quiet --release --manifest-path "$fuzz/Cargo.toml" \
      --example mfront_seeds -- "$fuzz/seeds/mfront_metadata"
  else
    echo "run.sh: no ogs library (NSPFEM_OGS_LIB): mfront_metadata starts without seeds" >&2
  fi
fi

log=$(mktemp "${TMPDIR:-/tmp}/nspfem-fuzz-$target.XXXXXX")
trap 'rm -f "$log"' EXIT
"${cargo[@]}" fuzz build "${flags[@]}" "$target"
set +e
# shellcheck disable=SC2086
"${cargo[@]}" fuzz run "${flags[@]}" "$target" "$corpus" "${seeds[@]}" -- \
  -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 ${FUZZ_ARGS:-} >"$log" 2>&1
rc=$?
set -e
# The start and what libFuzzer found, without the progress lines.
grep -vE '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse|INITED)' "$log" | tail -n 200 || true
executed=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -n 1 | awk '{print $2}' || true)
done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -n 1 || true)
echo "fuzz: $target: ${executed:-?} executions in $seconds s${done_line:+ ($done_line)}; libFuzzer exit $rc"
exit $rc
