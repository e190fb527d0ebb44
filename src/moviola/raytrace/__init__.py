"""The ray tracer: the frame's triangles in one scene (``scene``), traced by the compiled
kernels (``_kernels``: a SAH BVH and the tracing loop), drawn on the same canvas the
rasterizer draws on (``tracer.RayTracer``)."""
