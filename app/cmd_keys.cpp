// crushbench keys: every scene key with its type, default, accepted values, unit and meaning, as Markdown
// (the key table of app/io/scene_file.cpp; docs/scene_keys.md is this output).
#include <iostream>

#include "app/command.h"
#include "app/io/scene_file.h"

namespace {

const bool registered = crush::app::register_command(
    {"keys", "Print every scene key (type, default, accepted values, unit, meaning) as a Markdown table",
     [](CLI::App&) {
       return []() {
         std::cout << crush::io::scene_keys_markdown();
         return crush::app::kExitOk;
       };
     }});

}  // namespace
