$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Structure of paper_check/claims.yaml (see its header).  Checked with jsonschema by
  paper_check.inputs.validate_claims before the cross-references that JSON Schema
  cannot express (metric names, controllers, scenario keys of reason/evidence,
  kind-dependent statuses), which are checked in code.
type: object
additionalProperties: false
required: [schema_version, controllers, proposed, baseline, scenarios, tie_rule, claims]
$defs:
  text: {type: string, minLength: 1}
  text_or_map:
    oneOf:
      - {$ref: "#/$defs/text"}
      - {type: object, minProperties: 1, additionalProperties: {$ref: "#/$defs/text"}}
  names: {type: array, items: {$ref: "#/$defs/text"}}
  status: {enum: [reproduced, not_reproduced, inconclusive, not_checkable, consistent, inconsistent,
                  not_exercised]}
  number: {type: number}
  practical_status: {enum: [reproduced, not_reproduced, inconclusive, not_checkable, equivalent]}
properties:
  schema_version: {const: 2}
  controllers: {$ref: "#/$defs/names", minItems: 2}
  proposed: {$ref: "#/$defs/text"}
  baseline: {$ref: "#/$defs/text"}
  scenarios: {type: object, minProperties: 1, additionalProperties: {$ref: "#/$defs/text"}}
  tie_rule:
    type: object
    additionalProperties: false
    required: [safety_factor, rationale]
    properties:
      safety_factor: {type: number, minimum: 1}
      rationale: {$ref: "#/$defs/text"}
  findings:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [id, sentence]
      properties:
        id: {type: string, pattern: "^[a-z][a-z0-9-]*$"}
        sentence: {$ref: "#/$defs/text"}
  claims:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [id, kind, title, paper, scenarios]
      properties:
        id: {type: string, pattern: "^[a-z][a-z0-9-]*$"}
        kind: {enum: [claim, consistency]}
        data: {enum: [paper, saturation]}
        title: {$ref: "#/$defs/text"}
        checkable: {type: boolean}
        paper:
          type: array
          minItems: 1
          items:
            type: object
            additionalProperties: false
            required: [quote, where]
            properties:
              quote: {$ref: "#/$defs/text"}
              where: {$ref: "#/$defs/text"}
        interpretation: {$ref: "#/$defs/text"}
        metrics: {$ref: "#/$defs/names", minItems: 1}
        context_metrics: {$ref: "#/$defs/names"}
        scenarios: {$ref: "#/$defs/names", minItems: 1}
        relation:
          type: object
          additionalProperties: false
          required: [lhs, op, rhs]
          properties:
            lhs:
              oneOf: [{$ref: "#/$defs/text"}, {$ref: "#/$defs/names", minItems: 1}]
            op: {enum: ["<", "<=", ">", ">="]}
            rhs:
              oneOf:
                - {$ref: "#/$defs/text"}
                - {$ref: "#/$defs/number"}
                - {type: object, additionalProperties: false, required: [config],
                   properties: {config: {$ref: "#/$defs/text"}}}
            unit: {$ref: "#/$defs/text"}
        exercised_by:
          type: object
          additionalProperties: false
          required: [metric, op, value]
          properties:
            metric: {$ref: "#/$defs/text"}
            op: {enum: ["<", "<=", ">", ">="]}
            value: {type: number}
        rationale: {$ref: "#/$defs/text_or_map"}
        expected:
          oneOf:
            - {$ref: "#/$defs/status"}
            - {type: object, minProperties: 1, additionalProperties: {$ref: "#/$defs/status"}}
        reason: {$ref: "#/$defs/text_or_map"}
        evidence: {$ref: "#/$defs/text_or_map"}
        finding: {type: string, pattern: "^[a-z][a-z0-9-]*$"}
        expected_practical:
          oneOf:
            - {$ref: "#/$defs/practical_status"}
            - {type: object, minProperties: 1, additionalProperties: {$ref: "#/$defs/practical_status"}}
        practical_reason: {$ref: "#/$defs/text_or_map"}
