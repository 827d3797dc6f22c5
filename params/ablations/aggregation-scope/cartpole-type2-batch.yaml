# Ablation: Table 2 row 1 (Figure 2) with the original's dueling head: the max over the whole batch (defect 1); compare with params/dqn/cartpole/type2-softmax-t1-lr1e-4.yaml
algorithm: dqn
env: CartPole-v1
aggregation: max
policy: softmax
temperature: 1.0
learning_rate: 1.0e-4
episodes: 500
seeds: [0, 1, 2, 3, 4]
aggregation_scope: batch
label: "Type 2, batch-wide max (the seed's head)"
