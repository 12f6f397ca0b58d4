# The paper's claims, each judged from the grid's test phases (orchestration/claims.py) by the rule
# declared in docs/statistics.md; the rule functions are orchestration/claim_rules.py.
#
# One entry a claim and team size, in the order the tables print them:
#   id          the row's name (R: section 4 "Results", S: "Score differences", D: Discussion,
#               H: the headline comparisons, Q: the Introduction); "-alt": a second operationalisation
#   team_size   1 or 3; 0: both compared
#   sources     the paper's words as written, [section, words], several where it says it in several places
#   part        which comparison of the words the row judges (optional)
#   rule        the rule in words (what the tables print)
#   test        the rule function of orchestration/claim_rules.py and its arguments (the claim's team
#               size added); a list: every part must hold
#   headline    a row of the headline table (default false)
#   by_interval false for a rule decided by counting: outside the family-wise correction (default true)
- id: H1q
  team_size: 1
  sources: &h1q
  - [Abstract, Variants thereof outperform both Q(λ)-learning with CMACs and the evolutionary method ... PIPE]
  - [5 Conclusion, tends to outperform both PIPE and a Q(λ)/CMAC combination]
  part: vs CMAC-Q
  rule: 'CMAC model − CMAC-Q, mean final points over all five opponents: stratified score interval above 0'
  test: {rule: better, a: cmac_model, b: cmac_q, prs: [0.0, 0.25, 0.5, 0.75, 1.0]}
  headline: true
- id: H1p
  team_size: 1
  sources: *h1q
  part: vs PIPE
  rule: 'CMAC model − PIPE, mean final points over all five opponents: stratified score interval above 0'
  test: {rule: better, a: cmac_model, b: pipe, prs: [0.0, 0.25, 0.5, 0.75, 1.0]}
  headline: true
- id: H1b
  team_size: 1
  sources: &h1b
  - [5 Conclusion, Especially against better opponents CMAC models proved superior]
  rule: 'CMAC model − CMAC-Q and − PIPE, mean final points over Opponent(0, 0.25, 0.5): both stratified intervals above 0'
  test:
  - {rule: better, a: cmac_model, b: cmac_q, prs: [0.0, 0.25, 0.5]}
  - {rule: better, a: cmac_model, b: pipe, prs: [0.0, 0.25, 0.5]}
- id: H3q
  team_size: 3
  sources: *h1q
  part: vs CMAC-Q
  rule: 'CMAC model − CMAC-Q, mean final points over all five opponents: stratified score interval above 0'
  test: {rule: better, a: cmac_model, b: cmac_q, prs: [0.0, 0.25, 0.5, 0.75, 1.0]}
  headline: true
- id: H3p
  team_size: 3
  sources: *h1q
  part: vs PIPE
  rule: 'CMAC model − PIPE, mean final points over all five opponents: stratified score interval above 0'
  test: {rule: better, a: cmac_model, b: pipe, prs: [0.0, 0.25, 0.5, 0.75, 1.0]}
  headline: true
- id: H3b
  team_size: 3
  sources: *h1b
  rule: 'CMAC model − CMAC-Q and − PIPE, mean final points over Opponent(0, 0.25, 0.5): both stratified intervals above 0'
  test:
  - {rule: better, a: cmac_model, b: cmac_q, prs: [0.0, 0.25, 0.5]}
  - {rule: better, a: cmac_model, b: pipe, prs: [0.0, 0.25, 0.5]}
- id: R1a
  team_size: 1
  sources:
  - ['4 Results: 1-player', on average our CMAC model wins against almost all training programs]
  rule: wins on average (points interval above 1) against at least 4 of the 5 opponents
  test: {rule: wins_against_most, learner: cmac_model, at_least: 4}
- id: R1b
  team_size: 1
  sources:
  - ['4 Results: 1-player', Only against the best 1-player team (Pr = 0) it wins as often as it loses]
  rule: 'vs Pr 0: mean final points'' interval inside [1 − 0.5, 1 + 0.5]'
  test: {rule: about_even, learner: cmac_model, prs: [0.0]}
- id: R1c
  team_size: 1
  sources:
  - ['4 Results: 1-player', and often plays ties (it finds a blocking strategy leading to a 0-0 result)]
  rule: 'vs Pr 0: share of seeds whose final test is a tie above 1/4'
  test: {rule: share_rule, learner: cmac_model, prs: [0.0], event: final_tie, what: final ties, threshold: 0.25}
- id: R1d
  team_size: 1
  sources: &r1d
  - ['4 Results: 1-player', 'Against the worst two teams, CMAC model always finds winning strategies']
  part: 'as: every seed wins its final test'
  rule: every seed wins its final test vs Pr 1 and 0.75
  test: {rule: always_wins, learner: cmac_model, prs: [1.0, 0.75]}
  headline: true
  by_interval: false
- id: R1d-alt
  team_size: 1
  sources: *r1d
  part: 'as: every seed wins some test phase'
  rule: 'other operationalisation: every seed wins some test phase vs Pr 1 and 0.75'
  test: {rule: every_seed, learner: cmac_model, prs: [1.0, 0.75], event: won_some_phase, what: seeds winning some test phase}
  headline: true
  by_interval: false
- id: R1e
  team_size: 1
  sources:
  - ['4 Results: 1-player', CMAC-Q(λ) finds programs that on average win against the random team]
  rule: CMAC-Q wins on average vs Pr 1
  test: {rule: wins_on_average, learner: cmac_q, prs: [1.0]}
- id: R1f
  team_size: 1
  sources:
  - ['4 Results: 1-player', It learns to play about as well as the 75% random and 50% random teams]
  rule: 'CMAC-Q vs Pr 0.75 and 0.5: mean final points'' interval inside [1 − 0.5, 1 + 0.5]'
  test: {rule: about_even, learner: cmac_q, prs: [0.75, 0.5]}
- id: R1g
  team_size: 1
  sources:
  - ['4 Results: 1-player', CMAC-Q(λ) is no match against the best opponent]
  rule: CMAC-Q loses on average vs Pr 0 (points interval below 1)
  test: {rule: loses_on_average, learner: cmac_q, prs: [0.0]}
- id: R1h
  team_size: 1
  sources:
  - ['4 Results: 1-player', 'CMAC-Q(λ) is no match against the best opponent, and although it seems that performance jumps
      up at the end of the trial']
  rule: 'CMAC-Q vs Pr 0, the paired rule: of the seeds whose final points differ from the previous phase''s, the share that
    went up above 1/2 (its final test is its only greedy one)'
  test: {rule: jumps_at_end, learner: cmac_q, pr: 0.0}
- id: R1i
  team_size: 1
  sources:
  - ['4 Results: 1-player', PIPE is able to find programs beating the random team]
  rule: PIPE wins on average vs Pr 1
  test: {rule: wins_on_average, learner: pipe, prs: [1.0]}
- id: R1j
  team_size: 1
  sources:
  - ['4 Results: 1-player', and quite often discovers programs that win against 75% random teams]
  rule: 'PIPE vs Pr 0.75: share of seeds that win some test phase above 1/4'
  test: {rule: share_rule, learner: pipe, prs: [0.75], event: won_some_phase, what: seeds winning a phase, threshold: 0.25}
- id: R1k
  team_size: 1
  sources:
  - ['4 Results: 1-player', It encounters great difficulties in learning good strategies against the better teams]
  rule: PIPE loses on average vs Pr 0.5, 0.25 and 0
  test: {rule: loses_on_average, learner: pipe, prs: [0.0, 0.25, 0.5]}
- id: R3a
  team_size: 3
  sources: &r3a
  - ['4 Results: 3-players', 'Again, CMAC model always learns winning strategies against the worst 2 opponents']
  part: 'as: every seed wins its final test'
  rule: every seed wins its final test vs Pr 1 and 0.75
  test: {rule: always_wins, learner: cmac_model, prs: [1.0, 0.75]}
  headline: true
  by_interval: false
- id: R3a-alt
  team_size: 3
  sources: *r3a
  part: 'as: every seed wins some test phase'
  rule: 'other operationalisation: every seed wins some test phase vs Pr 1 and 0.75'
  test: {rule: every_seed, learner: cmac_model, prs: [1.0, 0.75], event: won_some_phase, what: seeds winning some test phase}
  headline: true
  by_interval: false
- id: R3b
  team_size: 3
  sources:
  - ['4 Results: 3-players', It loses on average against the best 3-player team (with Pr = 0.25)]
  rule: the CMAC model loses on average vs Pr 0.25
  test: {rule: loses_on_average, learner: cmac_model, prs: [0.25]}
- id: R3c
  team_size: 3
  sources:
  - ['4 Results: 3-players', this strategy mixture works better than always using the deterministic program (Pr = 0)]
  rule: the CMAC model's final points vs Pr 0 above those vs Pr 0.25 (Newcombe)
  test: {rule: better_against, learner: cmac_model, pr_a: 0.0, pr_b: 0.25}
- id: R3d
  team_size: 3
  sources:
  - ['4 Results: 3-players', against which CMAC model plays ties or even wins]
  rule: 'vs Pr 0: share of seeds losing their final test below 1/2'
  test: {rule: share_rule, learner: cmac_model, prs: [0.0], event: final_loss, what: final losses, threshold: 0.5, above: false}
- id: R3e
  team_size: 3
  sources:
  - ['4 Results: 3-players', CMAC-Q is clearly worse than CMAC model]
  rule: 'CMAC model − CMAC-Q, mean final points over all opponents: stratified score interval above 0'
  test: {rule: better, a: cmac_model, b: cmac_q, prs: [0.0, 0.25, 0.5, 0.75, 1.0]}
- id: R3f
  team_size: 3
  sources:
  - ['4 Results: 3-players', it learns to win only against the worst opponent]
  rule: CMAC-Q wins on average vs Pr 1, and its win share is below 1/2 against every other opponent
  test: {rule: only_wins_against, learner: cmac_q, prs: [1.0]}
- id: R3g
  team_size: 3
  sources:
  - ['4 Results: 3-players', PIPE performs well only against random and 75% random opponents]
  rule: PIPE wins on average vs Pr 1 and 0.75, and its win share is below 1/2 against the others
  test: {rule: only_wins_against, learner: pipe, prs: [1.0, 0.75]}
- id: R3h
  team_size: 3
  sources:
  - ['4 Results: 3-players', For the better opponents it runs into the same problems as mentioned above]
  rule: PIPE loses on average vs Pr 0.5, 0.25 and 0 (the rule of R1k, great difficulties)
  test: {rule: loses_on_average, learner: pipe, prs: [0.0, 0.25, 0.5]}
- id: S1a
  team_size: 1
  sources: &s1a
  - [4 Score differences, PIPE performs better against the weakest opponent than CMAC-models or CMAC-Q]
  rule: 'vs Pr 1: PIPE''s held-out best-phase goal difference above the CMAC model''s and CMAC-Q''s (bootstrap of the whole
    choice)'
  test: {rule: best_score_above, a: pipe, others: [cmac_model, cmac_q], pr: 1.0}
  headline: true
- id: S1b
  team_size: 1
  sources: &s1b
  - [4 Score differences, PIPE often cannot score against strong opponents]
  part: 'as: seeds that score in no test phase'
  rule: 'vs Pr 0 and 0.25: share of PIPE''s seeds that score in no test phase, mean over the two (stratified), above 1/4'
  test: {rule: share_rule, learner: pipe, prs: [0.0, 0.25], event: never_scores, what: seeds never scoring, threshold: 0.25}
- id: S1b-alt
  team_size: 1
  sources: *s1b
  part: 'as: seeds that score no goal in their final test'
  rule: 'other operationalisation: vs Pr 0 and 0.25, share of PIPE''s seeds that score no goal in their final test, mean over
    the two (stratified), above 1/4'
  test: {rule: share_rule, learner: pipe, prs: [0.0, 0.25], event: no_final_goal, what: seeds without a final goal, threshold: 0.25}
- id: S1c
  team_size: 1
  sources: &s1c
  - [4 Score differences, 'CMAC-models, however, do score against the good opponents']
  rule: 'vs Pr 0 and 0.25: share of the CMAC model''s seeds that score in some test phase, mean over the two (stratified),
    above 1/2'
  test: {rule: share_rule, learner: cmac_model, prs: [0.0, 0.25], event: scores, what: seeds scoring, threshold: 0.5}
- id: S1d
  team_size: 1
  sources: &s1d
  - [4 Score differences, and are able to find (at least once) winning policies against all opponents]
  rule: against every opponent some seed of the CMAC model wins some test phase
  test: {rule: won_at_least_once, learner: cmac_model}
  by_interval: false
- id: S1e
  team_size: 1
  sources:
  - [4 Score differences, 'in some experiments with the 1-player CMAC model, opponent(0.0) may continuously win 760-0 in test
      matches']
  rule: the largest goals against of any of the CMAC model's test phases vs Pr 0 within the table band of 760 (a factor of
    2)
  test: {rule: extreme, side: against, paper: 760, pr: 0.0}
  by_interval: false
- id: S1f
  team_size: 1
  sources:
  - [Table 1 note, Although CMAC-models were sometimes able to score 7 goals]
  rule: the largest goals for of any of the CMAC model's test phases vs Pr 0 within the table band of 7 (a factor of 2)
  test: {rule: extreme, side: for, paper: 7, pr: 0.0}
  by_interval: false
- id: S1g
  team_size: 1
  sources: &s1g
  - [4 Score differences, 'PIPE has a small advantage here, since it uses the best program of the last generation for testing
      and thus almost lets vanish the probability of testing a really bad policy']
  rule: 'per seed, the share of test phases lost by 50 goals or more, mean over all opponents (stratified): PIPE''s below
    1/20 and below the CMAC model''s'
  test: {rule: bad_policies, goals: 50, threshold: 0.05}
- id: D1a
  team_size: 1
  sources: &d1a
  - [4 Discussion, 'given sufficient experiences (5-20 learning games), the policy will hardly change anymore']
  rule: 'wins kept: of the CMAC model''s consecutive phases after 20 games without a restart between them and a win in the
    first, the share whose second is a win, per seed, mean over the opponents (stratified) above 80%'
  test: {rule: wins_kept, threshold: 0.8, after: 20}
- id: D1b
  team_size: 1
  sources: &d1b
  - [4 Discussion, tested strategies often remain either winners or losers]
  rule: the CMAC model's outcome kept between consecutive phases without a restart, minus the share kept if the phases were
    independent, per seed, mean over the opponents (stratified) above 0
  test: {rule: kept_beyond_independence}
- id: D1c
  team_size: 1
  sources: &d1c
  - [4 Discussion, the step-wise improvements shown in the learning curves are mainly due to multiple restarts]
  rule: of the CMAC model's improvements between consecutive phases, the share with a restart between them, per seed, mean
    over the opponents (stratified) above 1/2
  test: {rule: improvements_from_restarts}
- id: D1d
  team_size: 1
  sources: &d1d
  - [4 Discussion, They may result in continually losing policies (especially against better opponents)]
  rule: some seed of the CMAC model loses every test phase, and the share of such seeds over Pr 0, 0.25, 0.5 minus that over
    Pr 0.75, 1 (stratified) above 0
  test: {rule: continually_losing}
- id: D1e
  team_size: 1
  sources: &d1e
  - [4 Discussion, For such reasons we performed multiple restarts (1 up to more than 10)]
  rule: 'the CMAC model''s restarts per trial, every opponent: the median within [1, 10] and the largest above 10'
  test: {rule: restart_range, low: 1, high: 10}
  by_interval: false
- id: Q1
  team_size: 1
  sources: &q1
  - [1 Introduction, CMAC models can quickly learn to play a good soccer game]
  rule: after 20 training games (CMAC-Q's first test), the CMAC model's mean points over all opponents above CMAC-Q's (stratified
    score interval)
  test: {rule: better, a: cmac_model, b: cmac_q, prs: [0.0, 0.25, 0.5, 0.75, 1.0], games: 20}
- id: S3a
  team_size: 3
  sources: *s1a
  rule: 'vs Pr 1: PIPE''s held-out best-phase goal difference above the CMAC model''s and CMAC-Q''s (bootstrap of the whole
    choice)'
  test: {rule: best_score_above, a: pipe, others: [cmac_model, cmac_q], pr: 1.0}
- id: S3b
  team_size: 3
  sources: *s1b
  part: 'as: seeds that score in no test phase'
  rule: 'vs Pr 0 and 0.25: share of PIPE''s seeds that score in no test phase, mean over the two (stratified), above 1/4'
  test: {rule: share_rule, learner: pipe, prs: [0.0, 0.25], event: never_scores, what: seeds never scoring, threshold: 0.25}
- id: S3b-alt
  team_size: 3
  sources: *s1b
  part: 'as: seeds that score no goal in their final test'
  rule: 'other operationalisation: vs Pr 0 and 0.25, share of PIPE''s seeds that score no goal in their final test, mean over
    the two (stratified), above 1/4'
  test: {rule: share_rule, learner: pipe, prs: [0.0, 0.25], event: no_final_goal, what: seeds without a final goal, threshold: 0.25}
- id: S3c
  team_size: 3
  sources: *s1c
  rule: 'vs Pr 0 and 0.25: share of the CMAC model''s seeds that score in some test phase, mean over the two (stratified),
    above 1/2'
  test: {rule: share_rule, learner: cmac_model, prs: [0.0, 0.25], event: scores, what: seeds scoring, threshold: 0.5}
- id: S3d
  team_size: 3
  sources: *s1d
  rule: against every opponent some seed of the CMAC model wins some test phase
  test: {rule: won_at_least_once, learner: cmac_model}
  by_interval: false
- id: S3g
  team_size: 3
  sources: *s1g
  rule: 'per seed, the share of test phases lost by 50 goals or more, mean over all opponents (stratified): PIPE''s below
    1/20 and below the CMAC model''s'
  test: {rule: bad_policies, goals: 50, threshold: 0.05}
- id: D3a
  team_size: 3
  sources: *d1a
  rule: 'wins kept: of the CMAC model''s consecutive phases after 20 games without a restart between them and a win in the
    first, the share whose second is a win, per seed, mean over the opponents (stratified) above 80%'
  test: {rule: wins_kept, threshold: 0.8, after: 20}
- id: D3b
  team_size: 3
  sources: *d1b
  rule: the CMAC model's outcome kept between consecutive phases without a restart, minus the share kept if the phases were
    independent, per seed, mean over the opponents (stratified) above 0
  test: {rule: kept_beyond_independence}
- id: D3c
  team_size: 3
  sources: *d1c
  rule: of the CMAC model's improvements between consecutive phases, the share with a restart between them, per seed, mean
    over the opponents (stratified) above 1/2
  test: {rule: improvements_from_restarts}
- id: D3d
  team_size: 3
  sources: *d1d
  rule: some seed of the CMAC model loses every test phase, and the share of such seeds over Pr 0, 0.25, 0.5 minus that over
    Pr 0.75, 1 (stratified) above 0
  test: {rule: continually_losing}
- id: D3e
  team_size: 3
  sources: *d1e
  rule: 'the CMAC model''s restarts per trial, every opponent: the median within [1, 10] and the largest above 10'
  test: {rule: restart_range, low: 1, high: 10}
  by_interval: false
- id: Q3
  team_size: 3
  sources: *q1
  rule: after 20 training games (CMAC-Q's first test), the CMAC model's mean points over all opponents above CMAC-Q's (stratified
    score interval)
  test: {rule: better, a: cmac_model, b: cmac_q, prs: [0.0, 0.25, 0.5, 0.75, 1.0], games: 20}
- id: D0
  team_size: 0
  sources:
  - [4 Discussion, All methods perform better in the single agent case]
  rule: every learner's mean final points over all opponents higher with 1 player than with 3 (stratified score interval)
  test: {rule: single_agent_better}
  headline: true
