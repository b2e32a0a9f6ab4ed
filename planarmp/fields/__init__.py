"""Fields over the workspace: the grid navigation function (`navigation`), the car's potential
field on its control points (`potential`) and the certified random walks that escape its minima
(`walk_kernels`), which the `potential` planner uses."""
