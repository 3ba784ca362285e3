#!/usr/bin/env bash
# dustagg against LAMMPS's granular model (pair_style granular: jkr, viscoelastic damping, mindlin,
# sds rolling, marshall twisting) on the same samples, the same steps and the same core, interleaved
# over a few rounds: BAM2 5e4, PCA 5e4, an RBD cake of 5e4 on 70 x 70 um (static, no walls), and the
# same cake in its walls (LAMMPS: fix wall/gran with the same model). Prints each program's throughput
# in particle-steps/s (the median of the rounds, from each program's own loop timer) and the median and
# range of the rounds' ratios.
#
#   bench/peer_lammps.sh build/apps/dustagg/dustagg [STEPS=600] [ROUNDS=3] [CORE=0]
#
# The LAMMPS parameters are the silicate's (E, nu, surface energy, radius, density, sliding friction of
# the same order); the comparison is of throughput on the same contacts, not of trajectories (the two
# models differ in their damping and tangential laws). Skipped with a message where lmp is absent
# (Debian: apt-get install lammps).
set -euo pipefail
dustagg=$(realpath "$1"); steps=${2:-600}; rounds=${3:-3}; core=${4:-0}
if ! command -v lmp > /dev/null; then
  echo "skipped: LAMMPS is not installed (no lmp on PATH; apt-get install lammps)"
  exit 0
fi
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
pin() { taskset -c "$core" "$@"; }

# name  generator arguments  walls
samples=(
  "bam2_5e4|bam2 --n 50000 --seed 1|none"
  "pca_5e4|pca --n 50000 --seed 1|none"
  "rbd_cake_5e4|rbd --n 50000 --base-um 70 70 --seed 1|none"
  "rbd_cake_5e4_walls|rbd --n 50000 --base-um 70 70 --seed 1|box"
)

# A LAMMPS data file of a sample (ids from 1, one atom type, diameter and density per atom) and its box.
to_lammps() {
  "$dustagg" export "$1.h5" --format csv --output "$1.csv" > /dev/null
  awk -F, -v rho=2650 'NR > 2 { n++; id[n] = $1 + 1; x[n] = $2; y[n] = $3; z[n] = $4; d[n] = 2 * $8
      for (a = 2; a <= 4; a++) { if (n == 1 || $a < lo[a]) lo[a] = $a; if (n == 1 || $a > hi[a]) hi[a] = $a } }
    END { m = 4 * d[1]
      print "dustagg sample\n\n" n " atoms\n1 atom types\n"
      print lo[2] - m, hi[2] + m, "xlo xhi"; print lo[3] - m, hi[3] + m, "ylo yhi"; print lo[4] - m, hi[4] + m, "zlo zhi"
      print "\nAtoms # sphere\n"
      for (i = 1; i <= n; i++) printf "%d 1 %.17g %g %.17g %.17g %.17g\n", id[i], d[i], rho, x[i], y[i], z[i]
      printf "%.17g %.17g %.17g %.17g %.17g %.17g\n", lo[2], hi[2], lo[3], hi[3], lo[4], hi[4] > "'"$1"'.bounds" }' "$1.csv" > "$1.data"
}

# The same contact model for pairs and walls: silicate E = 54 GPa, nu = 0.17, surface energy 0.02 J/m^2.
model="jkr 54e9 0.5 0.17 0.02 damping viscoelastic tangential mindlin NULL 1.0 0.3 rolling sds 1e3 1e-12 0.1 twisting marshall"

lammps_input() {  # sample, walls
  read -r xlo xhi ylo yhi zlo zhi < "$1.bounds"
  cat <<IN
units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
read_data $1.data
pair_style granular
pair_coeff * * $model
neighbor 1.8e-7 bin
neigh_modify delay 0 every 1 check yes
fix integrate all nve/sphere
timestep 1.958e-10
thermo $steps
IN
  if [ "$2" = box ]; then  # floor and four sides at the cake's extent, as dustagg's box
    echo "fix floor all wall/gran granular $model yplane $(awk -v y="$ylo" 'BEGIN { print y - 6e-7 }') NULL"
    echo "fix sides_x all wall/gran granular $model xplane $(awk -v a="$xlo" -v b="$xhi" 'BEGIN { print a - 6e-7, b + 6e-7 }')"
    echo "fix sides_z all wall/gran granular $model zplane $(awk -v a="$zlo" -v b="$zhi" 'BEGIN { print a - 6e-7, b + 6e-7 }')"
  fi
  echo "run $steps"
}

dustagg_scene() {  # sample, walls
  cat <<SCENE
name = "peer"
[sample]
file = "$1.h5"
[projectiles]
count = 0
[effects]
walls = "$2"
[run]
steps = $steps
output_every = $steps
backend = "kokkos-serial"
SCENE
}

declare -A ours theirs
for entry in "${samples[@]}"; do
  IFS='|' read -r name generator walls <<< "$entry"
  # shellcheck disable=SC2086
  "$dustagg" generate $generator --output "$work/$name.h5" > /dev/null
  to_lammps "$work/$name"
  lammps_input "$work/$name" "$walls" > "$work/$name.in"
  dustagg_scene "$work/$name" "$walls" > "$work/$name.toml"
done
for round in $(seq "$rounds"); do
  for entry in "${samples[@]}"; do
    IFS='|' read -r name generator walls <<< "$entry"
    n=$(awk 'NR == 3 { print $1 }' "$work/$name.data")
    (cd "$work" && pin lmp -in "$name.in" -log "$name.log" -screen none)
    loop_s=$(awk '/^Loop time of/ { print $4 }' "$work/$name.log")
    theirs[$name]+="$(awk -v n="$n" -v s="$steps" -v t="$loop_s" 'BEGIN { printf "%.6g", n * s / t }') "
    rm -rf "$work/out_$name"
    pin "$dustagg" run "$work/$name.toml" --checkpoint-every 100000000 --output "$work/out_$name" > /dev/null 2>&1
    ours[$name]+="$(grep -o '"particle_steps_per_s": [0-9.e+]*' "$work/out_$name/summary.json" | awk '{ printf "%.6g", $2 }') "
  done
done
median() { tr ' ' '\n' | grep . | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
# The ratio of each round's two runs, taken minutes apart at most: the VM's speed drifts by more than that
# between rounds, and a ratio of the two medians would mix runs of different hours.
round_ratios() { paste -d' ' <(echo "$1" | tr ' ' '\n' | grep .) <(echo "$2" | tr ' ' '\n' | grep .) | awk '{ printf "%.6g ", $1 / $2 }'; }
printf "%-20s %12s %12s %8s %14s   (particle-steps/s, medians of %d rounds, %d steps, core %s)\n" \
  sample dustagg LAMMPS ratio "(min-max)" "$rounds" "$steps" "$core"
for entry in "${samples[@]}"; do
  IFS='|' read -r name generator walls <<< "$entry"
  a=$(echo "${ours[$name]}" | median); b=$(echo "${theirs[$name]}" | median)
  ratios=$(round_ratios "${ours[$name]}" "${theirs[$name]}")
  range=$(echo "$ratios" | tr ' ' '\n' | grep . | sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 } END { printf "%.2f-%.2f", lo, hi }')
  printf "%-20s %12.4g %12.4g %8.2f %14s\n" "$name" "$a" "$b" "$(echo "$ratios" | median)" "($range)"
done
