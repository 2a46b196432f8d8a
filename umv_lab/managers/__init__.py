"""Isaac-Lab-style managers: each turns a list of configured terms into one batched quantity."""
