# The pre-registered confirmatory round (issue #29, step 5), fixed before any of its seeds
# trained: written from the first round's claims.csv (commit a9c714e's checks, 08ac2e6's power)
# and committed before a single planned run exists; tests/test_confirm.py holds that it stays
# as committed, that every planned run's recorded commit descends from the commit that added it,
# and that its seeds are disjoint from every earlier run of the same configuration.
#
# Chosen: the claims that more fresh seeds decide within about 4 hours of training on two
# workers of this project's machines (cheapest first; estimated from the cost model, scaled by
# the Figure 4 replica runs' 16 minutes on an AMD EPYC against the model's 52 for DQN: about
# 2 hours in all), on both codes, and the decided claims whose verdict is fragile (Holm p within
# 10x of 0.05) where their runs are cheap. Left out for cost: the replica's DQN CartPole claims
# (68-400 seeds a side: 7 h and more), DQN Acrobot's spread (75 seeds a side, ~4 h), REINFORCE
# Acrobot's baseline at matched rates (an ablation's runs), and every claim with a wall-time
# check (more repeats, not seeds: make timings).
#
# Each claim is judged on its runs' seeds_read alone (fresh seeds 100 and up), with the test
# and margin of its first-round check, Holm over the confirmatory checks of each code; the
# report gives the confirmatory verdict, the first round's beside. A run is one configuration
# (its `from` params file's training fields, with the replica's defects for code replica) on
# the seeds first..last; runs of equal configuration are one run, read by several claims.
fixed: before any of its seeds trained; judged on these fresh seeds alone, the first round's verdict beside
seeds: 'first and last, inclusive: 100 and up, disjoint from every earlier run of each configuration (0-19);
  one run per configuration and code, a claim reads its seeds_read of each of its runs'
holm: over the confirmatory checks of each code
runs:
- id: dqn/cartpole/type1-softmax-t1-lr1e-4-confirm
  from: params/dqn/cartpole/type1-softmax-t1-lr1e-4.yaml
  code: study
  seeds:
  - 100
  - 120
- id: dqn/cartpole/type2-softmax-t1-lr1e-4-confirm
  from: params/dqn/cartpole/type2-softmax-t1-lr1e-4.yaml
  code: study
  seeds:
  - 100
  - 120
- id: dqn/cartpole/type1-softmax-t1-lr1e-3-confirm
  from: params/dqn/cartpole/type1-softmax-t1-lr1e-3.yaml
  code: study
  seeds:
  - 100
  - 104
- id: dqn/cartpole/type2-softmax-t1-lr1e-3-confirm
  from: params/dqn/cartpole/type2-softmax-t1-lr1e-3.yaml
  code: study
  seeds:
  - 100
  - 104
- id: dqn/cartpole/type1-egreedy-e0.01-lr1e-3-confirm
  from: params/dqn/cartpole/type1-egreedy-e0.01-lr1e-3.yaml
  code: study
  seeds:
  - 100
  - 104
- id: dqn/cartpole/type1-egreedy-e0.1-lr1e-3-confirm
  from: params/dqn/cartpole/type1-egreedy-e0.1-lr1e-3.yaml
  code: study
  seeds:
  - 100
  - 104
- id: dqn/cartpole/type2-egreedy-e0.01-lr1e-3-confirm
  from: params/dqn/cartpole/type2-egreedy-e0.01-lr1e-3.yaml
  code: study
  seeds:
  - 100
  - 104
- id: dqn/cartpole/type2-egreedy-e0.1-lr1e-3-confirm
  from: params/dqn/cartpole/type2-egreedy-e0.1-lr1e-3.yaml
  code: study
  seeds:
  - 100
  - 104
- id: reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3-confirm
  from: params/reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3.yaml
  code: study
  seeds:
  - 100
  - 169
- id: reinforce/cartpole/fig5-nobaseline-h32-lr5e-3-confirm
  from: params/reinforce/cartpole/fig5-nobaseline-h32-lr5e-3.yaml
  code: study
  seeds:
  - 100
  - 140
- id: reinforce/cartpole/baseline-h32-lr1e-2-clr1e-2-confirm
  from: params/reinforce/cartpole/baseline-h32-lr1e-2-clr1e-2.yaml
  code: study
  seeds:
  - 100
  - 169
- id: reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2-confirm
  from: params/reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2.yaml
  code: study
  seeds:
  - 100
  - 218
- id: reinforce/acrobot/fig6-nobaseline-h32-lr5e-3-confirm
  from: params/reinforce/acrobot/fig6-nobaseline-h32-lr5e-3.yaml
  code: study
  seeds:
  - 100
  - 218
- id: reinforce/acrobot/baseline-h24-lr1e-2-clr1e-2-confirm
  from: params/reinforce/acrobot/baseline-h24-lr1e-2-clr1e-2.yaml
  code: study
  seeds:
  - 100
  - 117
- id: reinforce/acrobot/baseline-h32-lr1e-3-clr1e-2-confirm
  from: params/reinforce/acrobot/baseline-h32-lr1e-3-clr1e-2.yaml
  code: study
  seeds:
  - 100
  - 117
- id: replica/dqn/acrobot/fig4-type1-softmax-t1-lr1e-3-confirm
  from: params/dqn/acrobot/fig4-type1-softmax-t1-lr1e-3.yaml
  code: replica
  seeds:
  - 100
  - 109
- id: replica/dqn/acrobot/fig4-type2-softmax-t1-lr1e-3-confirm
  from: params/dqn/acrobot/fig4-type2-softmax-t1-lr1e-3.yaml
  code: replica
  seeds:
  - 100
  - 109
- id: replica/dqn/acrobot/type1-egreedy-e0.01-lr1e-3-confirm
  from: params/dqn/acrobot/type1-egreedy-e0.01-lr1e-3.yaml
  code: replica
  seeds:
  - 100
  - 104
- id: replica/dqn/acrobot/type1-egreedy-e0.1-lr1e-3-confirm
  from: params/dqn/acrobot/type1-egreedy-e0.1-lr1e-3.yaml
  code: replica
  seeds:
  - 100
  - 104
- id: replica/dqn/acrobot/type2-egreedy-e0.01-lr1e-3-confirm
  from: params/dqn/acrobot/type2-egreedy-e0.01-lr1e-3.yaml
  code: replica
  seeds:
  - 100
  - 104
- id: replica/dqn/acrobot/type2-egreedy-e0.1-lr1e-3-confirm
  from: params/dqn/acrobot/type2-egreedy-e0.1-lr1e-3.yaml
  code: replica
  seeds:
  - 100
  - 104
- id: replica/reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3-confirm
  from: params/reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3.yaml
  code: replica
  seeds:
  - 100
  - 414
- id: replica/reinforce/cartpole/fig5-nobaseline-h32-lr5e-3-confirm
  from: params/reinforce/cartpole/fig5-nobaseline-h32-lr5e-3.yaml
  code: replica
  seeds:
  - 100
  - 414
- id: replica/reinforce/cartpole/baseline-h24-lr1e-2-clr1e-2-confirm
  from: params/reinforce/cartpole/baseline-h24-lr1e-2-clr1e-2.yaml
  code: replica
  seeds:
  - 100
  - 298
- id: replica/reinforce/cartpole/nobaseline-h64-lr1e-3-confirm
  from: params/reinforce/cartpole/nobaseline-h64-lr1e-3.yaml
  code: replica
  seeds:
  - 100
  - 121
- id: replica/reinforce/cartpole/baseline-h24-lr1e-3-clr1e-2-confirm
  from: params/reinforce/cartpole/baseline-h24-lr1e-3-clr1e-2.yaml
  code: replica
  seeds:
  - 100
  - 121
- id: replica/reinforce/cartpole/baseline-h32-lr1e-3-clr1e-2-confirm
  from: params/reinforce/cartpole/baseline-h32-lr1e-3-clr1e-2.yaml
  code: replica
  seeds:
  - 100
  - 121
- id: replica/reinforce/cartpole/baseline-h32-lr1e-2-clr1e-2-confirm
  from: params/reinforce/cartpole/baseline-h32-lr1e-2-clr1e-2.yaml
  code: replica
  seeds:
  - 100
  - 121
- id: replica/reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2-confirm
  from: params/reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2.yaml
  code: replica
  seeds:
  - 100
  - 152
- id: replica/reinforce/acrobot/fig6-nobaseline-h32-lr5e-3-confirm
  from: params/reinforce/acrobot/fig6-nobaseline-h32-lr5e-3.yaml
  code: replica
  seeds:
  - 100
  - 152
- id: replica/reinforce/acrobot/baseline-h24-lr1e-2-clr1e-2-confirm
  from: params/reinforce/acrobot/baseline-h24-lr1e-2-clr1e-2.yaml
  code: replica
  seeds:
  - 100
  - 136
- id: replica/reinforce/acrobot/baseline-h24-lr1e-3-clr1e-2-confirm
  from: params/reinforce/acrobot/baseline-h24-lr1e-3-clr1e-2.yaml
  code: replica
  seeds:
  - 100
  - 136
claims:
- claim: dqn-cartpole/type1-lower
  code: study
  runs: &id001
  - dqn/cartpole/type1-softmax-t1-lr1e-4-confirm
  - dqn/cartpole/type2-softmax-t1-lr1e-4-confirm
  seeds_read:
  - 100
  - 120
  test: Welch t-test, TOST ±10%
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 21 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.04932
    p_holm: 0.4932
- claim: dqn-cartpole/type1-sooner
  code: study
  runs: *id001
  seeds_read:
  - 100
  - 120
  test: log-rank
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 12 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.008753
    p_holm: 0.1225
- claim: dqn-cartpole/about-250
  code: study
  runs: *id001
  seeds_read:
  - 100
  - 120
  test: t-test, TOST ±25%
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (refuted) but fragile: Holm p 0.01737, within 10x of 0.05'
  first_round:
    outcome: refuted
    p: 0.0009143
    p_holm: 0.01737
- claim: dqn-cartpole/solved
  code: study
  runs: *id001
  seeds_read:
  - 100
  - 120
  test: t-test
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (confirmed) but fragile: Holm p 0.009027, within 10x of 0.05'
  first_round:
    outcome: confirmed
    p: 0.0004298
    p_holm: 0.009027
- claim: dqn-cartpole/softmax-general
  code: study
  runs:
  - dqn/cartpole/type1-softmax-t1-lr1e-3-confirm
  - dqn/cartpole/type2-softmax-t1-lr1e-3-confirm
  - dqn/cartpole/type1-egreedy-e0.01-lr1e-3-confirm
  - dqn/cartpole/type1-egreedy-e0.1-lr1e-3-confirm
  - dqn/cartpole/type2-egreedy-e0.01-lr1e-3-confirm
  - dqn/cartpole/type2-egreedy-e0.1-lr1e-3-confirm
  seeds_read:
  - 100
  - 104
  test: regression of log regret (HC2), TOST ±10%
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (confirmed) but fragile: Holm p 0.01755, within 10x of 0.05'
  first_round:
    outcome: confirmed
    p: 0.0009749
    p_holm: 0.01755
- claim: reinforce-cartpole/about-500
  code: study
  runs: &id002
  - reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3-confirm
  - reinforce/cartpole/fig5-nobaseline-h32-lr5e-3-confirm
  seeds_read:
  - 100
  - 140
  test: t-test
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 41 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.004823
    p_holm: 0.07235
- claim: reinforce-cartpole/baseline-lower
  code: study
  runs: *id002
  seeds_read:
  - 100
  - 140
  test: Welch t-test, TOST ±10%
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (confirmed) but fragile: Holm p 0.01932, within 10x of 0.05'
  first_round:
    outcome: confirmed
    p: 0.001136
    p_holm: 0.01932
- claim: reinforce-cartpole/baseline-sooner
  code: study
  runs: *id002
  seeds_read:
  - 100
  - 140
  test: log-rank
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (confirmed) but fragile: Holm p 0.02003, within 10x of 0.05'
  first_round:
    outcome: confirmed
    p: 0.001252
    p_holm: 0.02003
- claim: reinforce-cartpole/baseline-spread
  code: study
  runs: *id002
  seeds_read:
  - 100
  - 140
  test: seed bootstrap, against 0.75
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (refuted) but fragile: Holm p 0.0055, within 10x of 0.05'
  first_round:
    outcome: refuted
    p: 0.00025
    p_holm: 0.0055
- claim: reinforce-cartpole/best-row
  code: study
  runs:
  - reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3-confirm
  - reinforce/cartpole/baseline-h32-lr1e-2-clr1e-2-confirm
  seeds_read:
  - 100
  - 169
  test: Welch t-test, TOST ±10%
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 70 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.2841
    p_holm: 1.0
- claim: reinforce-acrobot/baseline-sooner
  code: study
  runs: &id003
  - reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2-confirm
  - reinforce/acrobot/fig6-nobaseline-h32-lr5e-3-confirm
  seeds_read:
  - 100
  - 218
  test: log-rank
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 76 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.03994
    p_holm: 0.4394
- claim: reinforce-acrobot/baseline-spread
  code: study
  runs: *id003
  seeds_read:
  - 100
  - 218
  test: seed bootstrap, against 0.75
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 119 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.1008
    p_holm: 0.7053
- claim: reinforce-acrobot/solved
  code: study
  runs: *id003
  seeds_read:
  - 100
  - 218
  test: Wilson score test
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (refuted) but fragile: Holm p 0.01386, within 10x of 0.05'
  first_round:
    outcome: refuted
    p: 0.0006932
    p_holm: 0.01386
- claim: reinforce-acrobot/best-row
  code: study
  runs:
  - reinforce/acrobot/baseline-h24-lr1e-2-clr1e-2-confirm
  - reinforce/acrobot/baseline-h32-lr1e-3-clr1e-2-confirm
  seeds_read:
  - 100
  - 117
  test: permutation test (mixture)
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 18 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.03175
    p_holm: 0.381
- claim: dqn-acrobot/type1-lower
  code: replica
  runs:
  - replica/dqn/acrobot/fig4-type1-softmax-t1-lr1e-3-confirm
  - replica/dqn/acrobot/fig4-type2-softmax-t1-lr1e-3-confirm
  seeds_read:
  - 100
  - 109
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (equivalent) but fragile: Holm p 0.03389, within 10x of 0.05'
  first_round:
    outcome: equivalent
    p: 0.001775
    p_holm: 0.03389
- claim: dqn-acrobot/softmax-general
  code: replica
  runs:
  - replica/dqn/acrobot/fig4-type1-softmax-t1-lr1e-3-confirm
  - replica/dqn/acrobot/type1-egreedy-e0.01-lr1e-3-confirm
  - replica/dqn/acrobot/type1-egreedy-e0.1-lr1e-3-confirm
  - replica/dqn/acrobot/fig4-type2-softmax-t1-lr1e-3-confirm
  - replica/dqn/acrobot/type2-egreedy-e0.01-lr1e-3-confirm
  - replica/dqn/acrobot/type2-egreedy-e0.1-lr1e-3-confirm
  seeds_read:
  - 100
  - 104
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (equivalent) but fragile: Holm p 0.03389, within 10x of 0.05'
  first_round:
    outcome: equivalent
    p: 0.001694
    p_holm: 0.03389
- claim: reinforce-cartpole/baseline-lower
  code: replica
  runs: &id004
  - replica/reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3-confirm
  - replica/reinforce/cartpole/fig5-nobaseline-h32-lr5e-3-confirm
  seeds_read:
  - 100
  - 414
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 315 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.1601
    p_holm: 1.0
- claim: reinforce-cartpole/baseline-sooner
  code: replica
  runs: *id004
  seeds_read:
  - 100
  - 414
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 142 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.1381
    p_holm: 1.0
- claim: reinforce-cartpole/about-500
  code: replica
  runs: *id004
  seeds_read:
  - 100
  - 414
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (refuted) but fragile: Holm p 0.005169, within 10x of 0.05'
  first_round:
    outcome: refuted
    p: 0.0002247
    p_holm: 0.005169
- claim: reinforce-cartpole/baseline-spread
  code: replica
  runs: *id004
  seeds_read:
  - 100
  - 414
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (refuted) but fragile: Holm p 0.0055, within 10x of 0.05'
  first_round:
    outcome: refuted
    p: 0.00025
    p_holm: 0.0055
- claim: reinforce-cartpole/solved
  code: replica
  runs: *id004
  seeds_read:
  - 100
  - 414
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'decided (confirmed) but fragile: Holm p 0.01742, within 10x of 0.05'
  first_round:
    outcome: confirmed
    p: 0.0008296
    p_holm: 0.01742
- claim: reinforce-cartpole/best-row
  code: replica
  runs:
  - replica/reinforce/cartpole/baseline-h24-lr1e-2-clr1e-2-confirm
  - replica/reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3-confirm
  seeds_read:
  - 100
  - 298
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 199 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.531
    p_holm: 1.0
- claim: reinforce-cartpole/short-rows
  code: replica
  runs:
  - replica/reinforce/cartpole/nobaseline-h64-lr1e-3-confirm
  - replica/reinforce/cartpole/fig5-nobaseline-h32-lr5e-3-confirm
  - replica/reinforce/cartpole/baseline-h24-lr1e-3-clr1e-2-confirm
  - replica/reinforce/cartpole/baseline-h32-lr1e-3-clr1e-2-confirm
  - replica/reinforce/cartpole/baseline-h24-lr1e-2-clr1e-2-confirm
  - replica/reinforce/cartpole/baseline-h32-lr1e-2-clr1e-2-confirm
  - replica/reinforce/cartpole/fig5-baseline-h32-lr1e-2-clr5e-3-confirm
  seeds_read:
  - 100
  - 121
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 22 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.00769
    p_holm: 0.1307
- claim: reinforce-acrobot/baseline-sooner
  code: replica
  runs: &id005
  - replica/reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2-confirm
  - replica/reinforce/acrobot/fig6-nobaseline-h32-lr5e-3-confirm
  seeds_read:
  - 100
  - 152
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 53 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.0154
    p_holm: 0.231
- claim: reinforce-acrobot/baseline-spread
  code: replica
  runs: *id005
  seeds_read:
  - 100
  - 152
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 39 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.00425
    p_holm: 0.0765
- claim: reinforce-acrobot/best-row
  code: replica
  runs:
  - replica/reinforce/acrobot/baseline-h24-lr1e-2-clr1e-2-confirm
  - replica/reinforce/acrobot/baseline-h24-lr1e-3-clr1e-2-confirm
  seeds_read:
  - 100
  - 136
  test: as the first round's check of this claim
  margin: 'as the first round''s: ±10% (directional, ''slightly''), ±25% (''about'', band widths), the
    bar (solved)'
  why: 'undecided: about 37 seeds a side at Holm''s worst-case level'
  first_round:
    outcome: inconclusive
    p: 0.1429
    p_holm: 1.0
