# Table 6, row 3's configuration on fresh seeds 5-9: the replica's "best row" of Table 6 (its
# seeds 0-4 under the original's code pick it) is checked on seeds that did not pick it; the
# study's run of this file stands beside it. No table or row key, so it fills no row
algorithm: reinforce
env: CartPole-v1
baseline: true
policy_hidden: 24
critic_hidden: 16
learning_rate: 1.0e-2
critic_learning_rate: 1.0e-2
episodes: 1000
seeds: [5, 6, 7, 8, 9]
label: "with baseline, 24 hidden, lr=1e-2, critic lr=1e-2, fresh seeds"
