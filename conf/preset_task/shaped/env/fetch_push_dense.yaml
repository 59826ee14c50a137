# The shaped reward of the HER paper's Figure 5, as seed 000 gives it: r(s, a, g) = -|g - s'_object|^2, the squared
# distance ("it performed best among the shaped rewards we have tried"); gymnasium's FetchPushDense is -|g - s'|.
dense_reward: squared_distance
