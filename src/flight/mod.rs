//! The eVTOL energy model and the POMDP environment (single and batched).
