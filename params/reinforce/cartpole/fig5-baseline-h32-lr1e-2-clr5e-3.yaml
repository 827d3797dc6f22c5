# Figure 5 of the original report with 20 seeds: REINFORCE with a learned baseline on CartPole-v1, as in baseline-h32-lr1e-2-clr5e-3.yaml
# (seeds 0-4 also serve that table row)
algorithm: reinforce
env: CartPole-v1
baseline: true
policy_hidden: 32
critic_hidden: 16
learning_rate: 1.0e-2
critic_learning_rate: 5.0e-3
episodes: 500
label: "with baseline, 32 hidden, lr=1e-2, critic lr=5e-3"
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
