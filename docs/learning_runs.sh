#!/bin/sh
# The runs behind the tables of docs/learning.md: every built-in law on both friction cases,
# norm-optimal ILC with a wrong model and with noise, and the paper's law with Q-filters.
# Usage: sh docs/learning_runs.sh [TRIALS] (default 1000); results in results/learning/.
set -u
TRIALS=${1:-1000}
COSIM=${COSIM:-target/release/cosim}
FMU=${FMU:-target/fmu/TwoLinkArm.fmu}
OUT=results/learning
mkdir -p "$OUT"
run() { # NAME ARGS...
    name=$1; shift
    echo "== $name: cosim ilc $*"
    "$COSIM" ilc --fmu "$FMU" --trials "$TRIALS" --out "$OUT/$name" "$@" > "$OUT/$name.log" 2>&1
    echo "   exit $? ($(tail -n 1 "$OUT/$name.log"))"
}
wrong_cv="--model-param m1=7.2 --model-param m2=4.8"
wrong_st="$wrong_cv"
for j in 1 2; do
    wrong_cv="$wrong_cv --model-param joint$j.fc=1.4 --model-param joint$j.fv=0.7"
    wrong_st="$wrong_st --model-param joint$j.alpha0=1.75 --model-param joint$j.alpha1=1.4"
    wrong_st="$wrong_st --model-param joint$j.alpha2=1.4 --model-param joint$j.beta1=1.05"
    wrong_st="$wrong_st --model-param joint$j.beta2=1.05"
done
for f in coulomb-viscous stribeck; do
    for law in norm-optimal pd p d current-iteration; do
        run "$f-$law" --friction "$f" --law "$law"
    done
    if [ "$f" = stribeck ]; then wrong=$wrong_st; else wrong=$wrong_cv; fi
    # shellcheck disable=SC2086
    run "$f-norm-optimal-wrong-model" --friction "$f" --law norm-optimal $wrong
    run "$f-norm-optimal-noise1e-5" --friction "$f" --law norm-optimal --noise 1e-5
    run "$f-norm-optimal-noise1e-4" --friction "$f" --law norm-optimal --noise 1e-4
    run "$f-pd-noise1e-5" --friction "$f" --law pd --noise 1e-5
    run "$f-pd-noise1e-4" --friction "$f" --law pd --noise 1e-4
    for q in 50 100 200; do
        run "$f-pd-q$q" --friction "$f" --law pd --q-filter "$q"
    done
done
# Norm-optimal with a decaying update gain under noise, and the paper's law at 400 Hz.
for f in coulomb-viscous stribeck; do
    for n in 1e-5 1e-4; do
        run "$f-norm-optimal-decay0.3-noise$n" --friction "$f" --law norm-optimal \
            --law-param decay=0.3 --noise "$n"
    done
    run "$f-pd-q400" --friction "$f" --law pd --q-filter 400
done
TRIALS=100 run stribeck-norm-optimal-decay1-noise1e-4 --friction stribeck --law norm-optimal \
    --law-param decay=1 --noise 1e-4
# What a decaying gain costs without noise (100 trials).
for f in coulomb-viscous stribeck; do
    for d in 0.3 1; do
        TRIALS=100 run "$f-norm-optimal-decay$d" --friction "$f" --law norm-optimal \
            --law-param decay="$d"
    done
done
