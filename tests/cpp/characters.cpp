/*
 * Checks the Unreal plugin's character tables (LipsyncCharacterTables.h) against the library:
 * every rig makes a session, every renamed channel exists in it, no channel is renamed twice.
 * Prints one canonical line per character, which tests/bindings.rs compares with the C# tables.
 *
 *   g++ -std=c++17 -Wall -Wextra -Werror -Iinclude -Ibindings/unreal/Lipsync/Source/Lipsync/Public \
 *       tests/cpp/characters.cpp target/release/liblipsync.a -lpthread -ldl -lm -o characters
 */
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "LipsyncCharacterTables.h"
#include "lipsync.hpp"

int main() {
    int failures = 0;
    for (const auto &character : lipsync::characters::kCharacters) {
        const std::string config = std::string("{\"rig\": ") + character.rig + "}";
        lipsync::Session session;
        if (lipsync::Session::try_create(config.c_str(), session) != LIPSYNC_STATUS_OK) {
            std::fprintf(stderr, "FAIL %s: %s\n", character.name, lipsync::last_error());
            failures++;
            continue;
        }
        const std::vector<std::string> names = session.channel_names();
        const std::set<std::string> channels(names.begin(), names.end());
        std::set<std::string> seen;
        std::string line = std::string("character ") + character.name + "|" + character.rig + "|";
        for (std::size_t i = 0; i < character.rename_count; i++) {
            const auto &r = character.renames[i];
            if (!channels.count(r.channel)) {
                std::fprintf(stderr, "FAIL %s: no channel %s in rig %s\n", character.name, r.channel, character.rig);
                failures++;
            }
            if (!seen.insert(r.channel).second) {
                std::fprintf(stderr, "FAIL %s: %s renamed twice\n", character.name, r.channel);
                failures++;
            }
            line += std::string(i ? ";" : "") + r.channel + "=" + r.morph;
        }
        std::printf("%s\n", line.c_str());
    }
    std::printf("characters (%zu): %s\n", lipsync::characters::kCharacterCount, failures ? "FAIL" : "ok");
    return failures ? 1 : 0;
}
