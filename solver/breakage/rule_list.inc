// THE list of breakage rules, one line each: CRUSH_RULE(name) for the function register_<name>_rule()
// that solver/breakage/rule_<name>.cpp defines. The order is the order of breakage_rule_names() (and of
// `crushbench rules`). Included twice by breakage_rule.cpp (declarations, then the list).
CRUSH_RULE(paper)
CRUSH_RULE(stress_plane)
CRUSH_RULE(random_pf)
CRUSH_RULE(never)
CRUSH_RULE(multi_fragment)
CRUSH_RULE(split_cell)
