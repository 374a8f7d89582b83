#!/bin/bash
# The vision stage's release campaigns (docs/vision.md "Measured figures"), one command each part:
#   tools/vision/closing_campaigns.sh BUILD_DIR OUT_DIR [detect] [robust] [fp] [shadows] [peers] [looks] [foreign]
# detect: detect_eval --paper-frames 300 (~1-2 min idle); robust: robust_eval 200/case at seeds 7, 3,
# 11 (~2-6 min); fp: 22 decoy streams of 5000 (~20 min); shadows: 15 decoy streams of 5000 under
# cast shadows, the canonical pad's (7), the helideck's (6) and the printed pad's (2) (~11 min); peers: the peers hard table (~1 min);
# looks: the helideck and printed pad, 200/case and 3 decoy streams each (~6 min); foreign: the foreign
# generator's frames, its looks and camera and its hard effects on both bases (~8 min). Outputs in
# OUT_DIR; progress.txt gets a line per part. Not part of CI (too long).
set -u
mkdir -p "$2"
B=$(cd "$1" && pwd)
O=$(cd "$2" && pwd)
shift 2
RE="$O/robust_eval"  # a copy, so that a rebuild during the run does not change the binary
cp "$B/tools/vision/robust_eval" "$RE"
negatives() {  # label, then robust_eval's arguments: one line per 5000-frame decoy stream
  local label=$1
  shift
  echo "$label $("$RE" --per-case 0 --negatives 5000 "$@" --out "$O/x.json" 2>/dev/null | grep negatives)"
}
for part in "$@"; do
  case $part in
    detect) "$B/tools/vision/detect_eval" --paper-frames 300 > "$O/detect300.txt" 2> "$O/detect300.err" ;;
    robust)
      for s in 7 3 11; do
        "$RE" --per-case 200 --negatives 0 --seed "$s" --out "$O/robust_$s.json" 2>/dev/null | grep -v "^robust_eval" > "$O/robust_$s.txt"
      done ;;
    fp)
      : > "$O/fp.txt"
      for s in 3 5 7 11 13 17 19 23 29 31 37 41 43; do negatives "contamination $s" --seed "$s" --negative-effect contamination >> "$O/fp.txt"; done
      for s in 3 5 7 11 13; do negatives "occlusion $s" --seed "$s" --negative-effect occlusion >> "$O/fp.txt"; done
      for s in 3 7 11 13; do negatives "plain $s" --seed "$s" >> "$O/fp.txt"; done ;;
    shadows)
      : > "$O/fp_shadows.txt"
      for s in 3 7 11 13 17 19 23; do negatives "shadows $s" --seed "$s" --negative-effect shadows >> "$O/fp_shadows.txt"; done
      for s in 3 7 11 13 19 23; do negatives "helideck_green shadows $s" --seed "$s" --look helideck_green --negative-effect shadows >> "$O/fp_shadows.txt"; done
      for s in 3 7; do negatives "dark_on_light shadows $s" --seed "$s" --look dark_on_light --negative-effect shadows >> "$O/fp_shadows.txt"; done ;;
    peers)
      (cd "$O" && "$B/tools/peers/shipland_peers" --paper-count 150 --no-long \
        --conditions clean,noise,blur,illumination,shadows,contamination,occlusion --per-frame > "$O/peers.txt" 2> "$O/peers.err") ;;
    looks)
      for lk in helideck_green dark_on_light; do
        "$RE" --per-case 200 --negatives 0 --seed 7 --look "$lk" --out "$O/look_$lk.json" 2>/dev/null | grep -v "^robust_eval" > "$O/look_$lk.txt"
        negatives "$lk plain" --seed 7 --look "$lk" >> "$O/looks_fp.txt"
        for e in contamination occlusion; do negatives "$lk $e" --seed 7 --look "$lk" --negative-effect "$e" >> "$O/looks_fp.txt"; done
      done ;;
    foreign)
      "$B/tools/vision/foreign_eval" --per-band 40 > "$O/foreign_real.txt" 2> "$O/foreign_real.err"
      "$B/tools/vision/foreign_eval" --per-band 40 --conditions occluded,dirty,shadowed --hard-on ideal > "$O/foreign_ideal.txt" 2> "$O/foreign_ideal.err" ;;
    *) echo "closing_campaigns.sh: unknown part '$part' (detect robust fp shadows peers looks foreign)" >&2; exit 2 ;;
  esac
  echo "$(date +%H:%M) $part done" >> "$O/progress.txt"
done
