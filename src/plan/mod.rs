//! Planners over the implicit 26-neighbour graph: Dijkstra and the exact
//! energy/time Pareto front.
