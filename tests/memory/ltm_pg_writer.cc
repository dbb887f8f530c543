// Test helper (memory_postgres_tests): four threads add events to the LTM
// store on PostgreSQL DSN argv[1] until killed, printing each id on stdout
// once Add returned OK (acknowledged), one per line.
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "locomem/memory/ltm_store.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: ltm_pg_writer DSN\n");
    return 2;
  }
  locomem::memory::LtmConfig config;
  config.store = locomem::memory::StoreKind::kPostgres;
  config.postgres.dsn = argv[1];
  auto store = locomem::memory::LtmStore::Open("", config);
  if (!store.ok()) {
    std::fprintf(stderr, "%s\n", store.status().ToString().c_str());
    return 1;
  }
  std::mutex out;
  std::vector<std::thread> writers;
  for (int w = 0; w < 4; ++w) {
    writers.emplace_back([&, w] {
      for (int i = 0; i < 1000000; ++i) {
        locomem::LtmEvent e;
        e.id = "w" + std::to_string(w) + "-" + std::to_string(i);
        e.ns = "kill";
        e.mode = locomem::Mode::kLevelGround;
        e.scores = {0.8, 0.1, 0.1, 0.7};
        e.timestamp = i;
        e.text_embedding = {1.0F, static_cast<float>(i % 7), 0.5F, 0.0F};
        e.image_embedding = {0.0F, 1.0F, static_cast<float>(w), 0.25F};
        auto id = (*store)->Add(e);
        if (!id.ok()) {
          std::fprintf(stderr, "%s\n", id.status().ToString().c_str());
          return;
        }
        std::lock_guard lock(out);
        std::printf("%s\n", id->c_str());
        std::fflush(stdout);
      }
    });
  }
  for (auto& t : writers) t.join();
  return 0;
}
