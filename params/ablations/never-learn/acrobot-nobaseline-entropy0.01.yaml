# Ablation: (seeds that never learn) Figure 6's run without baseline with an entropy bonus (entropy_coef 0.01), a standard remedy for a policy that collapses early; compare with params/reinforce/acrobot/fig6-nobaseline-h32-lr5e-3.yaml
algorithm: reinforce
env: Acrobot-v1
baseline: false
policy_hidden: 32
learning_rate: 5.0e-3
entropy_coef: 0.01
episodes: 500
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
label: "without baseline, lr=5e-3, entropy bonus 0.01"
