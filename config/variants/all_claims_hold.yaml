# No design point of the multiverse has every comparative claim holding at once;
# there is no all-claims-hold setting to ship (results/multiverse/joint.json).
{}
