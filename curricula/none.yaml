# No curriculum: every term keeps its configured weight and activation.
{}
