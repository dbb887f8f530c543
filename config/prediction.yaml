# locomem-prediction default configuration. Every key is optional; the values
# below are the built-in defaults (docs/METHOD.md's table where it has one).
# Unknown keys are rejected. Environment variables override the file
# (LOCOMEM_LISTEN, LOCOMEM_HTTP_LISTEN, LOCOMEM_MEMORY, LOCOMEM_DB,
# LOCOMEM_BACKEND, LOCOMEM_WORKERS, LOCOMEM_LOG_FORMAT, LOCOMEM_LOG_LEVEL,
# LOCOMEM_LLM_BASE_URL, LOCOMEM_LLM_MODEL, LOCOMEM_LLM_API_KEY / OPENAI_API_KEY,
# LOCOMEM_EMBED_BASE_URL, LOCOMEM_EMBED_MODEL, LOCOMEM_TLS_*, LOCOMEM_TOKENS_FILE,
# LOCOMEM_MEMORY_TLS_*, LOCOMEM_MEMORY_TOKEN[_FILE]) and flags override both.
server:
  listen: 127.0.0.1:50051         # gRPC
  http_listen: 127.0.0.1:8080     # REST gateway; "" disables it
  max_receive_bytes: 33554432     # 32 MiB: nine PNG frames fit; larger -> RESOURCE_EXHAUSTED
  http_max_body_bytes: 33554432   # larger REST bodies -> 413
  http_threads: 64                # REST: threads started with the server (one per open connection)
  http_max_connections: 512       # REST: the pool grows on demand up to this many threads/connections
  http_max_connections_per_client: 32   # per client address; more -> 503 (health probes still served); 0 = no cap
  http_header_timeout_ms: 10000   # request line + headers (and TLS handshake) -> else 408
  http_io_timeout_ms: 5000        # longest silence while a request is read or a response written
  http_min_body_bytes_per_second: 1024  # average body rate once http_header_timeout_ms passed -> else 408; 0 = none
  http_keep_alive_timeout_ms: 5000      # idle time between two requests of one connection
  workers: 4                      # prediction worker threads
  worker_nice: 0                  # nice value of the workers (0-19): above 0, admission and shedding run ahead of them
  image_threads: 1                # OpenCV threads per image operation (1: on the worker; more only spins)
  max_pending: 1024               # queued events before RESOURCE_EXHAUSTED
  default_timeout_ms: 30000       # per event when the client sets no deadline
  drain_timeout_ms: 10000         # graceful shutdown budget
  decision_budget_ms: 300         # capture to answer: late arrival + wait + run (0 = its deadline alone); an event past its latest start -> health NOT_SERVING
  decision_budget_from_capture: true  # a live event arriving later than its session's recent ones has that much less budget
  overload_action: shed           # an event that cannot start within the budget: shed -> RESOURCE_EXHAUSTED / REST 503, Retry-After; fast_path -> answered at once without memory (degraded); queue -> it waits
  max_queued_per_session: 256     # events of one session waiting; more -> RESOURCE_EXHAUSTED
  max_outstanding_per_principal: 768  # events of one token admitted and not finished; more -> RESOURCE_EXHAUSTED
  stream_max_outstanding_events: 256  # events of one StreamPredict not yet answered; more -> RESOURCE_EXHAUSTED in the stream
  stream_max_queued_results: 256  # results of one stream waiting for its client; one more cancels the stream
  stream_stall_timeout_ms: 10000  # a stream whose result cannot be written this long is cancelled
  grpc_max_threads: 256           # gRPC server threads (calls being handled + pollers); more calls -> RESOURCE_EXHAUSTED
  grpc_max_concurrent_streams: 100  # calls one HTTP/2 connection may have open; more -> refused (REFUSED_STREAM)
  grpc_max_calls_per_principal: 192  # calls of one token handled at once (streams too); more -> RESOURCE_EXHAUSTED; 0 = no cap
  grpc_first_message_timeout_ms: 10000  # a unary call whose message has not come this long after its headers -> DEADLINE_EXCEEDED
  speech_workers: 0               # speech recognition threads, before an event takes a worker (0 = one per core)
  speech_max_queued: 64           # spoken events waiting for or in recognition; more -> RESOURCE_EXHAUSTED / REST 503
  speech_budget_ms: 1000          # longest wait for a decoder (0 = the deadline alone); longer -> shed (speech_busy)
  speech_nice: 10                 # nice value of the speech threads: recognition yields the CPU to text events
  reuse_port: false               # SO_REUSEPORT on both listeners; false: a second instance cannot bind them
  max_clock_skew_seconds: 300     # events further ahead of the server clock -> INVALID_ARGUMENT (replays too)
  max_event_age_seconds: 86400    # live events older -> INVALID_ARGUMENT; 0 = no bound; `replay` (admin) lifts it
logging:
  format: text                    # text | json
  level: info
memory:
  address: embedded               # or HOST:PORT of locomem-memory, or a gRPC target URI of several
                                  # replicas: dns:///memory:50051, ipv4:10.0.0.1:50051,10.0.0.2:50051
  load_balancing: ""              # "" = round_robin (health-checked) for a URI, pick_first for HOST:PORT;
                                  # or round_robin | pick_first (docs/CONFIGURATION.md)
  db: locomem-prediction.db       # SQLite file of the embedded store
  call_timeout_ms: 2000           # cap of one memory call
  probe_interval_ms: 1000         # reachability probe of a remote store
  remote:                         # the link to a remote locomem-memory (docs/SECURITY.md)
    tls:
      ca_file: ""                 # CA of the memory server's certificate; set = TLS (env LOCOMEM_MEMORY_TLS_CA_FILE)
      cert_file: ""               # client certificate for mTLS (env LOCOMEM_MEMORY_TLS_CERT_FILE)
      key_file: ""                # its key (env LOCOMEM_MEMORY_TLS_KEY_FILE)
      server_name: ""             # name to verify; "" = host of address (env LOCOMEM_MEMORY_TLS_SERVER_NAME)
    token_file: ""                # file with the API token for the memory service; the token itself
                                  # never goes here (env LOCOMEM_MEMORY_TOKEN or LOCOMEM_MEMORY_TOKEN_FILE)
  stm:
    retention_seconds: 45         # docs/METHOD.md (paper table)
    max_entries_per_session: 256
    idle_eviction_seconds: 1800
    shards: 16
  ltm:                            # same keys as locomem-memory's ltm section
    index: exact                  # exact | hnsw
    sync: full                    # full | normal
    top_k: 5
    max_top_k: 100
    candidate_multiplier: 3       # 3k candidates per collection
    frame_rerank_pool: 64         # image candidates re-ranked by frame-set similarity
    prune_below: 0.1              # routine events under this importance are deleted
    busy_timeout_ms: 5000
    weights: {similarity: 0.65, importance: 0.2, confidence: 0.15}
    penalty: {discrepancy: 0.3, vagueness: 0.2, safety_factor: 0.7}
    reinforce: {after_accesses: 15, factor: 1.1, safety_factor: 1.2, max_importance: 1.0}
    decay: {rate_safety: 0.005, rate_routine: 0.03, floor_safety: 0.3, floor_routine: 0.05}   # per day
frames:                           # decoding limits of request images
  max_encoded_bytes: 8388608      # per image
  min_side: 32
  max_side: 4096
  max_pixels: 16000000
  working_side: 96                # JPEGs decoded at 1/2..1/8 scale keeping frames >= this side (0 = full); the LLM gets the original bytes
agent:                            # parsed by agent/ (AgentConfigFromYaml)
  backend: local                  # local | openai
  condition: stm+ltm              # nomem | stm | stm+ltm
  namespace: default              # LTM namespace
  guard:                          # docs/SAFETY.md
    enabled: true
    policy_file: ""               # empty = the built-in transition table
    # window_seconds: 45          # previous modes older than this are not judged against;
                                  # default: memory.stm.retention_seconds (set it to the memory
                                  # service's window when memory is remote)
    uncertain_previous_below: 0.5 # a previous final confidence below this is uncertain
    clear_max_vagueness: 0.35     # a clear, confident command: vagueness <= this,
    clear_max_discrepancy: 0.5    #   discrepancy <= this
    clear_min_confidence: 0.8     #   and confidence >= this; kept against an uncertain previous mode
    replacement_floor: 0.15       # best allowed replacement below this: conservative mode + needs_confirmation
  clarity:                        # clarity = 0.3(1-v) + 0.5(1-d) + 0.2c
    w_vagueness: 0.3
    w_discrepancy: 0.5
    w_confidence: 0.2
  threshold:                      # min(max, base + step * cycles)
    base: 0.35
    step: 0.01
    max: 0.75
  ltm_top_k: 5
  place_top_k: 8                  # place recall on every STM+LTM event; 0 = off (docs/MEMORY.md)
  self_label:                     # when an answer labels its own frames (docs/AGENT.md, step 7)
    max_vagueness: 0.35
    max_discrepancy: 0.25
    min_confidence: 0.8
  memory_conflict:                # trusted remembered scenes that disagree force refinement
    min_events: 2                 # 0 = off
    similarity: 0.7
  llm:                            # any OpenAI-compatible chat-completions server
    base_url: https://api.openai.com/v1   # env LOCOMEM_LLM_BASE_URL
    model: gpt-4o                         # env LOCOMEM_LLM_MODEL
    api_key: ""                           # env LOCOMEM_LLM_API_KEY or OPENAI_API_KEY
    temperature_perceive: 0.7
    temperature_refine: 0.5
    max_tokens: 600
    timeout_ms: 60000
    connect_timeout_ms: 5000
    max_attempts: 4
    initial_backoff_ms: 500
    max_backoff_ms: 8000
    max_retry_after_ms: 30000
    repair_attempts: 1
    image_detail: auto
    response_format: json_schema
    prompt_version: v1
  fallback:                       # backend openai: who answers when the LLM cannot (docs/AGENT.md)
    enabled: true
    backend: local
    circuit_failures: 3           # consecutive LLM failures that open the breaker; 0 = none
    circuit_open_ms: 30000        # cool-down before one probe call
    reserve_ms: 500               # time kept before the deadline for the fallback
  speech:                         # spoken commands: audio in requests (docs/SPEECH.md)
    recognizer: pocketsphinx      # pocketsphinx | openai | none
    max_audio_seconds: 10
    min_audio_seconds: 0.1
    max_audio_bytes: 4194304      # larger: 413 / RESOURCE_EXHAUSTED
    silence_dbfs: -50             # the loudest 20 ms must reach this level
    preload: false                # true: load the models at start, not on the first utterance
    pocketsphinx:
      model_dir: /usr/share/pocketsphinx/model/en-us
      language_model: domain      # domain | generic
      open_vocabulary_words: 2000
      open_vocabulary_mass: 0.05
      site_phrases_file: ""       # a site's command sentences, one per line
      site_dictionary_file: ""    # pronunciations of its new words: word PH ON EMES
      decoders: 0                 # parallel decoders; 0 = one per core
      decoder_options: ""         # PocketSphinx flags over the tuned defaults, e.g. "-beam 1e-60 -lw 8"
      noise_suppression: high     # off | low | moderate | high | very_high (WebRTC, before recognition)
      noise_prime_ms: 120         # 0-500: leading ms that warm the noise estimate (at most a quarter of the utterance)
    openai:                       # recognizer openai (env LOCOMEM_ASR_BASE_URL, _MODEL, _API_KEY)
      base_url: https://api.openai.com/v1
      model: whisper-1
      language: en
      timeout_ms: 5000
      connect_timeout_ms: 1000
      max_attempts: 2
      initial_backoff_ms: 200
      max_backoff_ms: 2000
      max_retry_after_ms: 5000
      default_confidence: 0.8
    fallback:                     # recognizer openai: PocketSphinx answers when the server cannot
      enabled: true
      circuit_failures: 3
      circuit_open_ms: 30000
      reserve_ms: 300
  embedder:
    text: hashed                  # hashed | openai
    image: descriptor
    text_dim: 768
    image_dim: 768
    openai:
      base_url: https://api.openai.com/v1
      model: text-embedding-ada-002
      timeout_ms: 10000
      max_attempts: 3
  local:
    # The local backend (docs/LOCAL_BACKEND.md); these equal the code defaults.
    # How the evidence is weighed is a fitted model, not a key here: the
    # namespace's model stored by `locomem memory import`, else this file's
    # model, else the built-in cold default ("Fitted fusion").
    fusion_model_file: ""         # a JSON model from `locomem memory fit --out`
    place_floor: 0.55             # frame-set similarity of an unrelated scene of the site
    place_span: 0.2
    place_kernel: 0.05
    place_voters: 5
    ltm_labelled_vote: 1.0        # trust: confirmed modes (calibration, feedback)
    ltm_self_labelled_vote: 0.6   # the system's answers to clear, consistent commands
    ltm_unlabelled_vote: 0.4      # its other answers (guard overrides never vote)
    ltm_min_similarity: 0.0
    ltm_text_floor: 0.55
    ltm_image_floor: 0.45
    analysis_side: 64
    use_visual: true
    command_phrases_file: ""      # a site's extra command phrases (docs/LOCAL_BACKEND.md, "Site phrases")
    rules: {}                     # cue/rule off switches, e.g. {path_obstacle: false} (docs/LOCAL_BACKEND.md, "Ablation")
security:                         # TLS, API tokens, rate limits of both ports: docs/SECURITY.md
  tls:
    cert_file: ""                 # PEM server certificate; set = TLS on gRPC and REST (env LOCOMEM_TLS_CERT_FILE)
    key_file: ""                  # its key (env LOCOMEM_TLS_KEY_FILE)
    client_ca_file: ""            # CA of client certificates: mTLS (env LOCOMEM_TLS_CLIENT_CA_FILE)
    require_client_cert: false    # refuse clients without one (env LOCOMEM_TLS_REQUIRE_CLIENT_CERT)
  tokens_file: ""                 # token file: access control on (env LOCOMEM_TOKENS_FILE; tokens also
                                  # from LOCOMEM_API_TOKENS / LOCOMEM_API_TOKENS_FILE, never from this file);
                                  # roles gateway, auditor, admin: config/tokens.example.yaml
  rate_limit:
    client: {rate_per_second: 0, burst: 1}    # per principal; 0 = off
    session: {rate_per_second: 0, burst: 1}   # per worker session; 0 = off
    max_keys: 100000
decisions:                        # the decision record of every answer: docs/DECISIONS.md
  enabled: true                   # kept in the memory's LTM store (SQLite, PostgreSQL, or the remote memory's);
                                  # read with GET /v1/decisions or DecisionService (auditor/admin/own gateway)
  config_version: ""              # your label of this configuration, copied into every record
  keep_inputs: none               # keep grid/audio bytes beside the record: none | safety_critical | all
  retention_days: 30              # kept inputs older than this are pruned (0 = no age limit)
  inputs_max_mb: 1024             # and the oldest beyond this size (0 = no size limit)
  prune_interval_s: 3600          # how often the service prunes them
