"""`harness bench`: how fast the training loops and the pipeline are, measured on the machine at hand."""
