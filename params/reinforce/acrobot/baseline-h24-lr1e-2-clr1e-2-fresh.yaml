# Table 8, row 3's configuration on fresh seeds 5-9: the "best row" claim of Table 8 is checked on
# seeds that did not pick the row (its table row keeps seeds 0-4); no table or row key, so it fills no row
algorithm: reinforce
env: Acrobot-v1
baseline: true
policy_hidden: 24
critic_hidden: 16
learning_rate: 1.0e-2
critic_learning_rate: 1.0e-2
episodes: 1000
seeds: [5, 6, 7, 8, 9]
label: "with baseline, 24 hidden, lr=1e-2, critic lr=1e-2, fresh seeds"
