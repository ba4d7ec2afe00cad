"""FieldError: a validation failure raised by a cross-field check, carrying the field path pydantic cannot know."""

from __future__ import annotations


class FieldError(ValueError):
    """`field` is relative to the model that raised it (harness/spec/claims/errors.py joins it to the model's own
    location), or to the claim's root for the cross-field checks (harness/spec/claims/consistency.py)."""

    def __init__(self, field: str, message: str):
        self.field, self.message = field, message
        super().__init__(f"{field}: {message}")
