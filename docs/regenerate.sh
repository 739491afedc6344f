#!/usr/bin/env bash
# Regenerates every figure and table of docs/reproduction.md (about 10 s after the build).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p anticipate-cli
bin=target/release/anticipate
tmp=$(mktemp -d)
$bin study --out docs/study
# The guide to the parameters (docs/parameters.md quotes docs/parameters/parameters.md).
$bin parameters --out docs/parameters > /dev/null
$bin koala --out "$tmp/default" > docs/figures/koala-default.txt
cp "$tmp"/default/*.png docs/figures/
$bin koala --forgetting discount --start 0 --heading backwards --out "$tmp/start0" > /dev/null
cp "$tmp/start0/fig10-discount.png" docs/figures/fig10-discount-start0.png
cp "$tmp/start0/fig11-discount.png" docs/figures/fig11-discount-start0.png
$bin koala --forgetting discount --seed 19 --out "$tmp/seed19" > /dev/null
cp "$tmp/seed19/fig10-discount.png" docs/figures/fig10-discount-seed19.png
$bin koala --behind -0.5 --out "$tmp/behind" > /dev/null
cp "$tmp/behind/fig10-discount.png" docs/figures/fig10-discount-behind.png
cp "$tmp/behind/fig11-discount.png" docs/figures/fig11-discount-behind.png
cp "$tmp/behind/fig11-power.png" docs/figures/fig11-power-behind.png
sed -i "s|$tmp/default|out/koala|" docs/figures/koala-default.txt
# Many rewards (Fig. 12) and the arena (docs/reproduction.md, "Many rewards").
$bin koala --many --out "$tmp/many" > docs/figures/koala-many.txt
cp "$tmp/many/fig12.png" docs/figures/fig12.png
$bin koala --many --boxes 60,190,320,450 --heights 1,0.5,0.8,0.35 --out "$tmp/four" > /dev/null
cp "$tmp/four/fig12.png" docs/figures/fig12-four.png
$bin koala --many --boxes 75,250,425 --heights 1,-1,1 --out "$tmp/punish" > /dev/null
cp "$tmp/punish/fig12.png" docs/figures/fig12-punishment.png
$bin arena --out "$tmp/arena" > docs/figures/arena-default.txt
cp "$tmp/arena/map.png" docs/figures/arena-map.png
sed -i "s|$tmp/many|out/koala|" docs/figures/koala-many.txt
sed -i "s|$tmp/arena|out/arena|" docs/figures/arena-default.txt
rm -rf "$tmp"
# The comparison with the discretized methods and `many` (docs/comparison.md), 6.5 to 11.5
# minutes on a shared 2-core machine (396 s, 421 s and 678 s measured).
$bin compare --out docs/compare > /dev/null
rm -f docs/compare/*.svg
# Acting on anticipations (docs/control.md), about 30 s.
for run in "corridor stationary position" "corridor foraging position" \
    "arena stationary position" "arena foraging position" \
    "arena stationary landmarks" "arena foraging landmarks"; do
    set -- $run
    $bin act --task "$1" --regime "$2" --sensors "$3" --steps 20000 --seeds 10 \
        --out "docs/control/$1-$2-$3" > /dev/null
    rm -f "docs/control/$1-$2-$3"/*.svg
done
