/**
 * @file test_main.cpp
 * @brief Runs every registered test in definition order and ends with the line
 * "N passed, M failed"; the exit status is non-zero if any test failed.
 */

#include <cstdio>
#include <vector>

#include "ImuTest.h"

namespace imutest {

TestCase*& registry() {
    static TestCase* head = nullptr;
    return head;
}

int& failures() {
    static int count = 0;
    return count;
}

void reportFailure(const char* file, int line, const char* expression) {
    std::printf("  %s:%d: CHECK(%s) failed\n", file, line, expression);
    failures()++;
}

}  // namespace imutest

int main() {
    std::vector<imutest::TestCase*> tests;
    for (imutest::TestCase* test = imutest::registry(); test != nullptr; test = test->next) {
        tests.insert(tests.begin(), test);  // the registry is built in reverse
    }
    int passed = 0;
    int failed = 0;
    for (imutest::TestCase* test : tests) {
        imutest::failures() = 0;
        test->function();
        if (imutest::failures() == 0) {
            passed++;
        } else {
            failed++;
            std::printf("FAIL %s\n", test->name);
        }
    }
    std::printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
