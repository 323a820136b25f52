-- PLACEHOLDER on branch h/campaign only: 0003 belongs to the layering work (issue 9), which had
-- not landed when the campaign schema (0004) was written, and the migration runner refuses
-- gaps. At merge, take the layering branch's file of this name.
SELECT 1;
