# Table 7, row 2 of the original report: REINFORCE without baseline on Acrobot-v1, 500 episodes; drawn in Figure 6
algorithm: reinforce
env: Acrobot-v1
baseline: false
policy_hidden: 32
learning_rate: 5.0e-3
episodes: 500
seeds: [0, 1, 2, 3, 4]
table: 7
row: 2
figure: 6
published_regret: 92454.6
label: "without baseline, 32 hidden, lr=5e-3"
results_from: "params/reinforce/acrobot/fig6-nobaseline-h32-lr5e-3.yaml"
