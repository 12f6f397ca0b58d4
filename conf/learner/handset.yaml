# A scripted team (not in the paper): a hand-set Q-table in the paper's own form (the
# mean over the 32 / 48 single-component filters, n_c = 20), played greedily. It shows the
# representation can express a winning policy (learners/scripted.py: HandSetTeam).
name: handset
