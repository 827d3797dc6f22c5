# Figure 6 of the original report with 20 seeds: REINFORCE with a learned baseline on Acrobot-v1, as in baseline-h32-lr1e-2-clr1e-2.yaml
# (seeds 0-4 also serve that table row)
algorithm: reinforce
env: Acrobot-v1
baseline: true
policy_hidden: 32
critic_hidden: 16
learning_rate: 1.0e-2
critic_learning_rate: 1.0e-2
episodes: 500
label: "with baseline, 32 hidden, lr=1e-2, critic lr=1e-2"
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
