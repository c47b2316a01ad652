"""Power analysis by simulation for a study design (``evakit power``)."""
