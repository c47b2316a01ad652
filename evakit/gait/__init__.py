"""Gait library: canonical skeleton, BVH import/export, walk cycles, procedural gaits."""
