# @package _global_
# The best-supported reading of the fidelity study (docs/fidelity.md), chosen by the
# rule declared there before the paper-protocol run: among the readings consistent with the
# most of the paper's facts (F3, F4: no reading reached F1 or F2), the highest mean final
# points against Opponent(1.0) over 30 study seeds. That is `nc10`: n_c = 10 (11) cells per
# filter, which the paper's Discussion reports as giving "similar levels of performance".
# It does NOT reproduce the paper (docs/fidelity.md): it is the study's best guess, not a fix.
reading: paper_fit
learner:
  n_c: 10
