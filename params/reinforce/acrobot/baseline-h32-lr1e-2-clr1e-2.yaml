# Table 8, row 4 of the original report: REINFORCE with a learned baseline (critic 16 hidden) on Acrobot-v1, 500 episodes; drawn in Figure 6
algorithm: reinforce
env: Acrobot-v1
baseline: true
policy_hidden: 32
critic_hidden: 16
learning_rate: 1.0e-2
critic_learning_rate: 1.0e-2
episodes: 500
seeds: [0, 1, 2, 3, 4]
table: 8
row: 4
figure: 6
published_regret: 67496.4
label: "with baseline, 32 hidden, lr=1e-2, critic lr=1e-2"
results_from: "params/reinforce/acrobot/fig6-baseline-h32-lr1e-2-clr1e-2.yaml"
