// crushbench rules: the registered breakage rules (solver/breakage/rule_list.inc), each with its one-line
// description and the parameters it declares (name, default, accepted range, unit, meaning). Read from the
// registry, so a new rule appears here by itself.
#include <cstdio>
#include <iostream>
#include <string>

#include "app/command.h"
#include "solver/breakage/breakage_rule.h"

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

const bool registered = crush::app::register_command(
    {"rules", "List the registered breakage rules with their parameters (set in [breakage.params])",
     [](CLI::App&) {
       return []() {
         for (const std::string& name : crush::breakage_rule_names()) {
           std::cout << name << ": " << crush::breakage_rule_description(name) << "\n";
           const std::vector<crush::RuleParameter>& params = *crush::breakage_rule_parameters(name);
           if (params.empty()) std::cout << "  (no parameters of its own)\n";
           for (const crush::RuleParameter& p : params)
             std::cout << "  " << p.name << " = " << number(p.default_value) << " (" << crush::rule_parameter_range(p)
                       << ", unit " << p.unit << "): " << p.meaning << "\n";
         }
         std::cout << "Shared by the rules: breakage.sigma_C, sigma_T, sigma_S, d0, weibull_m, pf, beta, diameter "
                      "(crushbench keys). Set a rule's own: [breakage.params] NAME = VALUE or --set "
                      "breakage.params.NAME=VALUE.\n";
         return crush::app::kExitOk;
       };
     }});

}  // namespace
