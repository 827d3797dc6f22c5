# The replica: every params file of the study (the table rows, the figures' runs at 10 or 20
# seeds, the fresh-seed runs of the best-row claims; not the ablations) as the original's own
# code ran it, all of its defects at once on top of the file's own configuration, so that both
# codes are judged on the same seeds. Its runs are named replica/<run id> (reports/runs/replica/...
# for the full profile) and train their own seeds: a row that takes its seeds from a wider run in
# the study trains them itself here.
#
# Where the listings are ambiguous, this follows what they do:
# - defect 1: Listing 4's `self.advantage.mean()` / `torch.max(self.advantage)` reduce over the
#   whole batch tensor (every state and action), not per state.
# - defect 2: Listing 3 copies the target inside update(), `if episode % 20 == 0`, so at every
#   gradient step of episodes 0, 20, 40, ... and never in between.
# - defect 3: the old gym API's single `done` is True at the 500-step time limit too, and the
#   TD target multiplies by (1 - done): the last step of a truncated episode does not bootstrap.
# - defect 5: `env.reset(seed=seed)` at every episode (Listings 5 and 9).
# - defect 4 (REINFORCE with baseline, Listing 8): the critic's loss is taken on
#   `torch.tensor(value_list, requires_grad=True)`, a new leaf, so the critic never learns (4a);
#   the actor's weight is `Gt - value` with Gt standardised per episode and value the critic's
#   raw output (4b). The listing's standardisation line is cut off after the mean; we divide by
#   the per-episode standard deviation, as the rest of the line implies.
# Not replicated: defect 6 (weights built before seeding) only changes which random initial
# weights a seed gets, not how they learn.
of: study
dqn:
  aggregation_scope: batch          # defect 1
  target_sync: seed_episodes        # defect 2
  time_limit_as_termination: true   # defect 3
  reset_seed_every_episode: true    # defect 5
reinforce:
  time_limit_as_termination: true   # defect 3 (reaches only a trained critic's targets)
  reset_seed_every_episode: true    # defect 5
  critic_trained: false             # defect 4a
  baseline_scale: raw               # defect 4b
