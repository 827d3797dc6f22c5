# Ablation: Table 3 row 3 with the original's dueling head: the mean over the whole batch (defect 1); compare with params/dqn/acrobot/type1-egreedy-e0.1-lr1e-3.yaml
algorithm: dqn
env: Acrobot-v1
aggregation: mean
policy: epsilon_greedy
epsilon: 0.1
epsilon_min: 1.0e-4
epsilon_decay: 0.99
learning_rate: 1.0e-3
episodes: 1000
seeds: [0, 1, 2, 3, 4]
aggregation_scope: batch
label: "Type 1, batch-wide mean (the seed's head)"
