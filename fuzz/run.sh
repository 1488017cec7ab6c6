#!/usr/bin/env bash
# Coverage-guided fuzzing of the file parsers (docs/testing.md, "Fuzzing").
#
#   fuzz/run.sh [SECONDS] [TARGET...]
#
# Runs each target (default: all) for SECONDS (default 600) with libFuzzer through cargo fuzz
# on the nightly toolchain, one process on one core, then minimises its corpus into
# fuzz/corpus/TARGET (committed). Each run starts from that corpus, the repository's assets of
# the target's format and fuzz/seeds/TARGET. Crashes land in fuzz/artifacts/TARGET; each one
# becomes a fix and a regression test in the normal test suite. The figures of a run
# (executions, exec/s, crashes) are printed at the end and kept in fuzz/work/TARGET.log.
set -euo pipefail

cd "$(dirname "$0")/.."
root="$PWD"
seconds="${1:-600}"
shift || true
all=(scene_ron obj_mesh model_json controls checkpoint result_file training_log)
targets=("$@")
[ "${#targets[@]}" -gt 0 ] || targets=("${all[@]}")

if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked
fi

# the asset files of a target's format (its seeds besides fuzz/seeds/TARGET).
assets_of() {
    case "$1" in
        scene_ron) ls assets/scenes/*.ron ;;
        obj_mesh) ls assets/objects/*.obj assets/finger/meshes/*.obj assets/finger/cages/*.txt \
            assets/finger/contacts/*.txt ;;
        model_json) ls assets/models/*.json ;;
        training_log) ls assets/models/*.csv ;;
        *) ;;
    esac
}

# Inputs are text files of a few KB; longer seeds are cut at this length. The committed corpus
# keeps inputs of at most corpus_max_len bytes (a few hundred KB per target); the seeds bring the
# longer valid files back at the start of every run.
max_len=16384
corpus_max_len=1024
for t in "${targets[@]}"; do
    work="$root/fuzz/work/$t"
    corpus="$root/fuzz/corpus/$t"
    rm -rf "$work" "$work.min"
    mkdir -p "$work" "$corpus" "$root/fuzz/artifacts/$t"
    for f in $(assets_of "$t") fuzz/seeds/"$t"/*; do
        [ -f "$f" ] && cp "$f" "$work/seed_$(basename "$f")"
    done
    echo "fuzz: $t for ${seconds} s"
    # -jobs=1 -workers=1: one fuzzing process in the background of the driver (its output
    # goes to fuzz-0.log), on one of the machine's cores.
    status=0
    cargo +nightly fuzz run --debug-assertions "$t" "$work" "$corpus" -- \
        -max_total_time="$seconds" -max_len="$max_len" -jobs=1 -workers=1 \
        -artifact_prefix="$root/fuzz/artifacts/$t/" >"$root/fuzz/work/$t.driver.log" 2>&1 ||
        status=$?
    # libFuzzer's job writes fuzz-0.log into the directory it runs in.
    for log in fuzz-0.log fuzz/fuzz-0.log; do
        if [ -f "$log" ]; then mv "$log" "$root/fuzz/work/$t.log"; fi
    done
    grep -hE "DONE|Done [0-9]+ runs|ERROR|panicked" "$root/fuzz/work/$t.log" \
        "$root/fuzz/work/$t.driver.log" 2>/dev/null | tail -3 || true
    echo "fuzz: $t exit status $status, crashes: $(ls "$root/fuzz/artifacts/$t" | wc -l)"
    # minimise: the smallest inputs (cut at corpus_max_len) that keep the coverage of the work
    # dir and the old corpus.
    mkdir -p "$work.min"
    cargo +nightly fuzz run --debug-assertions "$t" "$work.min" "$work" "$corpus" -- \
        -merge=1 -max_len="$corpus_max_len" >"$root/fuzz/work/$t.merge.log" 2>&1
    rm -rf "$corpus"
    mv "$work.min" "$corpus"
    echo "fuzz: $t corpus $(ls "$corpus" | wc -l) files, $(cat "$corpus"/* | wc -c) bytes"
done
