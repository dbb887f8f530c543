openapi: 3.0.3
info:
  title: locomem-prediction REST gateway
  version: 0.1.0
  description: |
    Locomotion-mode prediction for exoskeleton wearers from a spoken command and
    nine field-of-view frames, with per-session short-term memory and long-term
    vector memory. The same service is available over gRPC
    (locomem.v1.PredictionService, proto/locomem/v1/prediction.proto; the
    decision records as locomem.v1.DecisionService, decisions.proto); REST
    answers use protobuf's JSON mapping of the same messages, except the
    decision records, which are their canonical JSON bodies. See docs/API.md.
servers:
  - url: http://127.0.0.1:8080
paths:
  /v1/predict:
    post:
      summary: Predict the locomotion mode of one event
      description: |
        Events of one session run in arrival order. Give either `grid` (one 3x3
        grid image) or `frames` (nine images), JPEG or PNG.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/PredictJsonRequest'}
          multipart/form-data:
            schema: {$ref: '#/components/schemas/PredictFormRequest'}
      responses:
        '200':
          description: The full result
          headers:
            X-Request-Id:
              schema: {type: string}
              description: Id of this prediction in the service's logs
          content:
            application/json:
              schema: {$ref: '#/components/schemas/PredictResult'}
        '400': {$ref: '#/components/responses/Error'}
        '413': {$ref: '#/components/responses/Error'}
        '415': {$ref: '#/components/responses/Error'}
        '429': {$ref: '#/components/responses/Error'}
        '503': {$ref: '#/components/responses/Error'}
        '504': {$ref: '#/components/responses/Error'}
  /v1/sessions/{id}:
    parameters:
      - {name: id, in: path, required: true, schema: {type: string}, description: worker session id}
    get:
      summary: The session's short-term memory, newest first
      responses:
        '200':
          description: STM entries and rendered context lines
          content:
            application/json:
              schema: {$ref: '#/components/schemas/GetSessionResponse'}
        '404': {$ref: '#/components/responses/Error'}
        '503': {$ref: '#/components/responses/Error'}
    delete:
      summary: End the session (clear its STM and clarity-threshold counter)
      responses:
        '200':
          description: Whether the session existed
          content:
            application/json:
              schema:
                type: object
                properties:
                  existed: {type: boolean}
        '503': {$ref: '#/components/responses/Error'}
  /v1/feedback:
    post:
      summary: Confirm the mode of an earlier event (stored in LTM as a label)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/FeedbackRequest'}
      responses:
        '200':
          description: The label was stored
          content:
            application/json:
              schema:
                type: object
                properties:
                  eventId: {type: string}
                  confirmedMode: {$ref: '#/components/schemas/LocomotionMode'}
        '400': {$ref: '#/components/responses/Error'}
        '404': {$ref: '#/components/responses/Error'}
        '503': {$ref: '#/components/responses/Error'}
  /v1/decisions:
    get:
      summary: A page of decision records, in commit order (seq ascending)
      description: |
        The tamper-evident records of the service's answers (docs/DECISIONS.md,
        "Access"). An admin or auditor token sees every record of the namespaces
        it may use; a gateway token only the records of its own answers. With a
        remote memory they are read from the locomem-memory that stores them. 501
        when the service keeps no records (decisions.enabled false, or a database
        in memory).
      parameters:
        - {name: namespace, in: query, schema: {type: string}, description: 'LTM namespace; default: the deployment default'}
        - {name: session_id, in: query, schema: {type: string}, description: only this worker session}
        - {name: from, in: query, schema: {$ref: '#/components/schemas/Timestamp'}, description: 'capture time, seconds (or RFC 3339), inclusive'}
        - {name: to, in: query, schema: {$ref: '#/components/schemas/Timestamp'}, description: 'capture time, seconds (or RFC 3339), exclusive'}
        - {name: mode, in: query, schema: {type: string}, description: 'final mode: display name, abbreviation or number 1-12'}
        - {name: needs_confirmation, in: query, schema: {type: boolean}}
        - {name: page_token, in: query, schema: {type: string}, description: the next_page_token of the previous page, with the same filters}
        - {name: page_size, in: query, schema: {type: integer, minimum: 1, maximum: 500, default: 50}}
      responses:
        '200':
          description: The records and the token of the next page
          content:
            application/json:
              schema: {$ref: '#/components/schemas/DecisionPage'}
        '400': {$ref: '#/components/responses/Error'}
        '401': {$ref: '#/components/responses/Error'}
        '403': {$ref: '#/components/responses/Error'}
        '501': {$ref: '#/components/responses/Error'}
  /v1/decisions/{event_id}:
    parameters:
      - {name: event_id, in: path, required: true, schema: {type: string}}
      - {name: namespace, in: query, schema: {type: string}, description: 'LTM namespace; default: the deployment default'}
    get:
      summary: The decision record of one event (the newest, for an event id answered twice)
      responses:
        '200':
          description: The record
          content:
            application/json:
              schema: {$ref: '#/components/schemas/DecisionRecord'}
        '400': {$ref: '#/components/responses/Error'}
        '401': {$ref: '#/components/responses/Error'}
        '403': {$ref: '#/components/responses/Error'}
        '404': {$ref: '#/components/responses/Error'}
        '501': {$ref: '#/components/responses/Error'}
  /healthz:
    get:
      summary: Liveness (the process answers)
      responses:
        '200':
          description: Alive
          content:
            application/json:
              schema:
                type: object
                properties:
                  status: {type: string, enum: [ok]}
  /readyz:
    get:
      summary: Readiness (serving; also reports degraded memory and draining)
      responses:
        '200':
          description: Serving (possibly degraded)
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Readiness'}
        '503':
          description: Not serving yet, or draining
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Readiness'}
  /metrics:
    get:
      summary: Prometheus metrics (text exposition format 0.0.4)
      responses:
        '200':
          description: Metrics
          content:
            text/plain:
              schema: {type: string}
components:
  responses:
    Error:
      description: The one error shape
      content:
        application/json:
          schema: {$ref: '#/components/schemas/Error'}
  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, status, message]
          properties:
            code: {type: integer, description: HTTP status, example: 400}
            status: {type: string, description: canonical gRPC code name, example: INVALID_ARGUMENT}
            message: {type: string, description: what exactly is wrong}
            reason:
              type: string
              description: a finer cause under the code, when there is one (503 OVERLOADED = shed, retry after Retry-After)
              enum: [PAYLOAD_TOO_LARGE, UNSUPPORTED_MEDIA_TYPE, URI_TOO_LONG, RANGE_NOT_SATISFIABLE, REQUEST_TIMEOUT, OVERLOADED]
    Condition:
      type: string
      description: Memory condition of the ablation (CONDITION_UNSPECIFIED = the deployment's); any case, and the names nomem, stm, stm+ltm, no_mem, stm_only, stm_ltm, stmonly are accepted too (docs/METHOD.md)
      enum: [CONDITION_UNSPECIFIED, NO_MEM, STM_ONLY, STM_LTM]
    LocomotionMode:
      type: string
      enum: [LOCOMOTION_MODE_UNSPECIFIED, CONSTRUCTION_LADDER_DOWN_CLIMBING, CONSTRUCTION_LADDER_UP_CLIMBING,
             VERTICAL_LADDER_DOWN_CLIMBING, VERTICAL_LADDER_UP_CLIMBING, LEVEL_GROUND_NAVIGATION,
             LOW_SPACE_NAVIGATION, SITTING_DOWN, STANDING_UP, STAIR_ASCENSION, STAIR_DESCENSION,
             STEPPING_OVER_BOX, STEPPING_OVER_PIPE]
    Timestamp:
      description: Capture time, seconds (number or numeric string) or RFC 3339 (e.g. 2026-03-01T08:15:30Z); default = server clock
      oneOf:
        - {type: number, minimum: 0}
        - {type: string}
    PredictJsonRequest:
      type: object
      additionalProperties: false
      required: [session_id]
      description: the command as text (command), as audio (audio), or both (the text wins; the transcript is reported)
      properties:
        session_id: {type: string, description: 'worker session; required (400 when missing or empty)', minLength: 1, maxLength: 128}
        event_id: {type: string, description: generated when absent}
        command: {type: string, description: transcribed spoken command, maxLength: 2000}
        audio: {type: string, format: byte, description: 'the spoken command, base64: WAV PCM 16-bit mono/stereo 8-48 kHz or Ogg/Opus, at most speech.max_audio_seconds (10 s) and speech.max_audio_bytes (4 MiB, else 413); docs/SPEECH.md'}
        timestamp: {$ref: '#/components/schemas/Timestamp'}
        grid: {type: string, format: byte, description: one 3x3 grid image, base64 (a data URL is accepted)}
        frames:
          type: array
          minItems: 9
          maxItems: 9
          items: {type: string, format: byte}
          description: nine frames, base64, chronological
        condition: {$ref: '#/components/schemas/Condition'}
        backend: {type: string, description: 'local | openai (when configured)'}
        namespace: {type: string, description: LTM namespace}
        disable_guard: {type: boolean, description: ablations only}
        wait_for_llm: {type: boolean}
        true_mode: {type: string, description: ground truth of evaluation replays; never used for prediction}
    PredictFormRequest:
      type: object
      required: [session_id]
      properties:
        grid: {type: string, format: binary}
        audio: {type: string, format: binary, description: 'the spoken command (WAV or Ogg/Opus), instead of or besides command'}
        frames:
          type: array
          items: {type: string, format: binary}
          description: nine repeated parts (or frame1..frame9)
        frame1: {type: string, format: binary}
        command: {type: string}
        session_id: {type: string, description: 'worker session; required (400 when missing or empty)'}
        event_id: {type: string}
        timestamp: {type: string}
        condition: {type: string}
        backend: {type: string}
        namespace: {type: string}
        disable_guard: {type: string, enum: ['true', 'false']}
    Scores:
      type: object
      properties:
        confidence: {type: number}
        vagueness: {type: number}
        discrepancy: {type: number}
        importance: {type: number}
    Perception:
      type: object
      properties:
        mode: {$ref: '#/components/schemas/LocomotionMode'}
        modeName: {type: string, example: Level-Ground Navigation}
        chainOfThought: {type: string}
        scores: {$ref: '#/components/schemas/Scores'}
        environment: {type: string}
        primaryObject: {type: string}
        secondaryObjects: {type: array, items: {type: string}}
        spatialRelationship: {type: string}
        shortSummary: {type: string}
        modeProbabilities: {type: array, items: {type: number}}
        needsConfirmation:
          type: boolean
          description: the backend is unsure (conflict, a hazard preferred over a more probable routine mode, or p < 0.5); ask the worker
        confirmationReason: {type: string}
        conflict: {$ref: '#/components/schemas/ModeConflict'}
    ModeConflict:
      type: object
      description: the command and the scene disagree; both candidates
      properties:
        commandMode: {$ref: '#/components/schemas/LocomotionMode'}
        commandProbability: {type: number}
        sceneMode: {$ref: '#/components/schemas/LocomotionMode'}
        sceneProbability: {type: number}
    LtmHit:
      type: object
      properties:
        event:
          type: object
          description: the stored event (embeddings omitted)
        textSimilarity: {type: number}
        imageSimilarity: {type: number}
        similarity: {type: number}
        penalty: {type: number}
        composite: {type: number}
    PredictResult:
      type: object
      properties:
        eventId: {type: string}
        sessionId: {type: string}
        requestId: {type: string}
        revision: {type: integer}
        provisional: {type: boolean}
        perception: {$ref: '#/components/schemas/Perception'}
        initial: {$ref: '#/components/schemas/Perception'}
        clarity: {type: number}
        threshold: {type: number}
        refined: {type: boolean}
        retrieved: {type: array, items: {$ref: '#/components/schemas/LtmHit'}}
        guard:
          type: object
          properties:
            overridden: {type: boolean, description: the final mode is not the model's}
            originalMode: {$ref: '#/components/schemas/LocomotionMode'}
            previousMode:
              description: the mode judged against; LOCOMOTION_MODE_UNSPECIFIED when none is within the STM window
              allOf: [{$ref: '#/components/schemas/LocomotionMode'}]
            reason: {type: string, description: why the mode was replaced or kept}
            needsConfirmation:
              type: boolean
              description: >-
                the final mode is the conservative one (level ground, or the safest allowed mode), answered
                because no allowed mode was probable enough; its confidence is its own probability. Confirm
                with the worker (docs/SAFETY.md).
            kept: {type: boolean, description: a forbidden transition kept because the previous mode was uncertain and the command clear and confident}
        backend: {type: string}
        fallbackReason: {type: string}
        transcript:
          type: object
          description: requests with audio only; what the recogniser heard
          properties:
            text: {type: string}
            confidence: {type: number, description: 'in [0,1]; a low one raises the vagueness'}
            recognizer: {type: string, description: pocketsphinx | openai}
            usedAsCommand: {type: boolean, description: false when the command sent as text won}
            audioSeconds: {type: number}
            decodeMs: {type: number}
            fallbackReason: {type: string, description: why the fallback recogniser answered, when it did}
        degraded: {type: boolean, description: memory unreachable, answered in NoMem}
        condition: {$ref: '#/components/schemas/Condition'}
        timings:
          type: array
          items:
            type: object
            properties:
              stage: {type: string}
              ms: {type: number}
        llmTokens: {type: string, description: int64 as a string (protobuf JSON)}
        timestamp: {type: number}
    GetSessionResponse:
      type: object
      properties:
        sessionId: {type: string}
        entries:
          type: array
          items:
            type: object
            properties:
              eventId: {type: string}
              timestamp: {type: number}
              mode: {$ref: '#/components/schemas/LocomotionMode'}
              command: {type: string}
              environment: {type: string}
              primaryObject: {type: string}
              shortSummary: {type: string}
              scores: {$ref: '#/components/schemas/Scores'}
        lines: {type: array, items: {type: string}}
    FeedbackRequest:
      type: object
      additionalProperties: false
      required: [event_id, confirmed_mode]
      properties:
        event_id: {type: string}
        confirmed_mode:
          description: enum name, display name ("Stair Ascension") or number 1..12
          oneOf:
            - {$ref: '#/components/schemas/LocomotionMode'}
            - {type: string}
            - {type: integer, minimum: 1, maximum: 12}
        session_id: {type: string}
    DecisionRecord:
      type: object
      description: |
        Every field of the record's canonical body (docs/DECISIONS.md, "What a
        record holds"), with prev_sha256 and record_sha256: a line of
        `locomem decisions export --format jsonl`. Field names are the body's
        (snake_case), not protobuf's JSON mapping.
      additionalProperties: true
      properties:
        seq: {type: integer}
        event_id: {type: string}
        session_id: {type: string}
        namespace: {type: string}
        principal: {type: string}
        capture_time: {type: number}
        received_at: {type: number}
        answered_at: {type: number}
        input: {type: object}
        condition: {type: string, enum: [nomem, stm, stm+ltm]}
        evidence: {type: object}
        outcome: {type: object}
        timings: {type: array, items: {type: object}}
        versions: {type: object}
        prev_sha256: {type: string}
        record_sha256: {type: string}
        feedback:
          type: array
          description: |
            GET /v1/decisions/{event_id} only: the confirmed modes sent for the
            event (SubmitFeedback), oldest first. Not part of the hashed body.
          items:
            type: object
            properties:
              confirmed_mode: {type: string, description: the mode's exact name}
              principal: {type: string}
              at: {type: number, description: wall-clock seconds}
              decision_seq: {type: integer, description: the record corrected}
              decision_sha256: {type: string, description: that record's record_sha256}
    DecisionPage:
      type: object
      properties:
        decisions: {type: array, items: {$ref: '#/components/schemas/DecisionRecord'}}
        next_page_token: {type: string, description: empty on the last page}
    Readiness:
      type: object
      properties:
        status: {type: string, enum: [serving, degraded, not_serving, draining]}
        memory: {type: string, enum: [reachable, unreachable]}
        memory_mode: {type: string, enum: [embedded, remote]}
