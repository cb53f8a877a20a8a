#!/usr/bin/env bash
# Every pipeline of tunnelid on the bundled samples, as the README lists them. Outputs in results/
# (--overwrite: a rerun replaces the previous outputs whole).
set -euo pipefail
cd "$(dirname "$0")/.."
tunnelid fit flutter sample_data/flat_plate_forced -o results/flutter --notation polimi --overwrite
tunnelid fit static sample_data/static_deck -o results/static --overwrite
tunnelid flutter results/flutter/flutter_derivatives.csv --structure sample_data/structures/iabse_storebaelt.toml -o results/stability --overwrite
tunnelid flutter --model quasi-steady --static results/static --structure sample_data/structures/iabse_storebaelt.toml -o results/stability_qs --overwrite
tunnelid fit admittance sample_data/gust_flat_plate -o results/admittance --resolution 0.5 --overwrite
tunnelid fit viv sample_data/viv_twin_box -o results/viv --overwrite
tunnelid fit radiation sample_data/platforms/IEA-15-240-RWT-UMaineSemi.1 -o results/radiation --overwrite
tunnelid simulate floater sample_data/platforms/oc3_spar.toml -o results/floater --overwrite
tunnelid check hil sample_data/hil_semi --prediction sample_data/hil_semi/prediction.outb -o results/hil --overwrite
tunnelid export derivatives results/flutter/flutter_derivatives.csv -o results/grid --grid 2:16:0.5 --overwrite
tunnelid report results/flutter results/static results/stability results/admittance results/viv results/radiation results/floater results/hil -o results/report --overwrite
echo "all outputs in results/"
