#!/bin/bash
# Every main-protocol run pooled: the twentieth pass's sets with r38d (harvest seeds 26-28, the
# defaults with the default expert) added: harvest 25 runs, wipe 22 runs.
# Usage (from the repository root): docs/results/issue11/twenty-first-pass/all_main_protocol.sh \
#   [drc-experiment] > docs/results/issue11/twenty-first-pass/all_main_protocol.txt
EXTRA_HARVEST="r34b-harvest-defaults-baseline-s20 r34b-harvest-defaults-baseline-s21
  r34b-harvest-defaults-baseline-s22 r35h-harvest-defaults-s23 r35h-harvest-defaults-s24
  r35h-harvest-defaults-s25 r38d-harvest-defaults-s26 r38d-harvest-defaults-s27
  r38d-harvest-defaults-s28" \
EXTRA_WIPE="r35w-wipe-defaults-s20 r35w-wipe-defaults-s21 r35w-wipe-defaults-s22" \
  exec "$(dirname "$0")/../nineteenth-pass/all_main_protocol.sh" "$@"
