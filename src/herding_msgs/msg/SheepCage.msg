# Cage verification result for one sheep (paper section 7, Algorithm 3).
# Distances in metres; potentials are the planner's distance-based potential p_d.

string sheep_name
bool caged
string[] chain                     # caging chain: herder names in order around the sheep
float64 chain_width                # omega(g): half the longest chain segment [m]
float64 distance_to_nearest_herder # d(y) [m]
float64 margin                     # d(y) - omega(g) [m]; > 0 when caged
float64 fence_potential            # p_d(omega(g)): the potential of the cage's weakest point
float64 potential                  # p_d(d(y)): the sheep's own potential
string reason                      # why the sheep is not caged (empty when caged)
