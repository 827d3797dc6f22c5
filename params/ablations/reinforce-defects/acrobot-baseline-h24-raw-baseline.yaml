# Ablation: Table 8 row 1 with one defect of the original's code: the critic's raw value subtracted from per-episode standardised returns (defect 4, second half); compare with params/reinforce/acrobot/baseline-h24-lr1e-3-clr1e-2.yaml
algorithm: reinforce
env: Acrobot-v1
baseline: true
policy_hidden: 24
critic_hidden: 16
learning_rate: 1.0e-3
critic_learning_rate: 1.0e-2
episodes: 1000
seeds: [0, 1, 2, 3, 4]
baseline_scale: raw
label: "raw baseline on standardised returns"
